#!/usr/bin/env python3
"""Comparison table of a `runner configs/dagger.yaml` run (or dagger_mini / dagger_pixels_expert).

usage: plugins/dagger/study_table.py RUN_DIR      -> prints markdown; writes RUN_DIR/study.md
Rows: expert / BC / DAgger (mean ± std, 95 % CI, lap rate, tiles, episodes), the shift
diagnostic of BC (shift_bc) and of each DAgger round (dagger/curve.json), and stage wall times.
Boxplot data: RUN_DIR/eval_*/eval.json per_episode; learning curve: RUN_DIR/dagger/curve.json.
"""
import json
import os
import sys

run = sys.argv[1]
s = json.load(open(os.path.join(run, "summary.json")))["stages"]
out = ["| policy | mean ± std | 95 % CI | lap rate | tiles | episodes |", "|---|---|---|---|---|---|"]
for name, label in [("eval_expert", "expert"), ("eval_bc", "BC"), ("eval_dagger", "DAgger")]:
    e = s.get(name)
    if not e or e.get("status") != "done":
        out.append(f"| {label} | (not run) | | | | |")
        continue
    out.append(f"| {label} | {e['mean_reward']:.1f} ± {e['std_reward']:.1f} | [{e['ci95_low']:.1f}, {e['ci95_high']:.1f}] | "
               f"{e.get('final_info_mean', {}).get('lap_finished', float('nan')):.2f} | {e.get('final_info_mean', {}).get('tiles_visited', float('nan')):.1f} | {e['episodes']} |")
out += ["", "| distribution shift (MSE to the expert action, env space) | expert states | learner's own states | ratio | learner reward (diag. episodes) |",
        "|---|---|---|---|---|"]
sb = s.get("shift_bc")
if sb and sb.get("status") == "done":
    out.append(f"| BC | {sb['expert_states_loss']:.4f} | {sb['learner_states_loss']:.4f} | {sb['learner_states_loss'] / sb['expert_states_loss']:.1f} | {sb['learner_mean_reward']:.1f} |")
curve_path = os.path.join(run, "dagger", "curve.json")
curve = json.load(open(curve_path)) if os.path.exists(curve_path) else []
for r in curve:
    sh = r.get("shift")
    if sh and sh.get("expert_states_loss") is not None:
        out.append(f"| DAgger round {r['round']} | {sh['expert_states_loss']:.4f} | {sh['learner_states_loss']:.4f} | "
                   f"{sh['learner_states_loss'] / sh['expert_states_loss']:.1f} | {sh['learner_mean_reward']:.1f} |")
if curve:
    out += ["", "| DAgger round | beta | labels (total) | new labels | train loss | val loss | eval mean ± std (episodes) | 95 % CI | lap rate |",
            "|---|---|---|---|---|---|---|---|---|"]
    for r in curve:
        ev = r.get("eval", {})
        ci = f"[{ev['ci95_low']:.1f}, {ev['ci95_high']:.1f}]" if ev else ""
        evs = f"{ev['mean_reward']:.1f} ± {ev['std_reward']:.1f} ({ev['episodes']})" if ev else ""
        out.append(f"| {r['round']} | {r['beta']:.2f} | {r['labels']} | {r.get('new_labels', '')} | {r.get('train_loss', float('nan')):.4f} | "
                   f"{r.get('val_loss', float('nan')):.4f} | {evs} | {ci} | {ev.get('final_info_mean', {}).get('lap_finished', float('nan')):.2f} |")
out += ["", "| stage | wall time (s) |", "|---|---|"]
total = 0
for name, st in s.items():
    w = st.get("wall_time_s")
    if w is not None:
        total += w
        out.append(f"| {name} | {w:.0f} |")
out.append(f"| **total (stages)** | **{total:.0f}** |")
bench = s.get("bc", {}).get("bench")
if bench:
    out += ["", f"BC throughput (batch {bench['batch_size']}, {bench['torch_threads']} torch threads): raw libtorch loop "
            f"{bench['raw_samples_per_s']:.0f} samples/s, data pipeline {bench['pipeline_samples_per_s']:.0f} samples/s "
            f"({100 * bench['pipeline_over_raw']:.0f} %); whole BC training {s['bc'].get('samples_per_s', 0):.0f} samples/s."]
text = "\n".join(out) + "\n"
open(os.path.join(run, "study.md"), "w").write(text)
print(text, end="")
