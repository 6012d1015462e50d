#!/usr/bin/env python3
"""Result table of the label-budget study from its runs' summary.json files.

usage: summarize.py RESULTS_DIR[,RESULTS_DIR...] OUT_DIR   (each RESULTS_DIR holds seed*/summary.json;
several dirs: runs of the same spec made for different budgets are pooled per seed)
Per (method, budget): the mean reward over the seeds that finished, a 95 % Student-t CI over the
seed means (n-1 dof; none with one seed), the pooled episode mean, lap rate and tiles, and the
number of labelled transitions used. Writes OUT_DIR/results.md and OUT_DIR/results.csv.
"""
import glob
import json
import os
import re
import sys

import il  # the framework's statistics (PYTHONPATH=build/python): the same intervals as its reports

res_dir, out_dir = sys.argv[1], sys.argv[2]
rows = {}
for path in sorted(p for d in res_dir.split(",") for p in glob.glob(os.path.join(d, "seed*", "summary.json"))):
    seed = re.search(r"seed(\d+)", path).group(1)
    st = json.load(open(path))["stages"]
    for name, s in st.items():
        m = re.fullmatch(r"eval_(bc|dagger)_(\d+)", name)
        if not m or s.get("status") != "done":
            continue
        method, e = m.group(1), int(m.group(2))
        train = st.get(f"{method}_{e}", {})
        labels = train.get("train_transitions") if method == "bc" else train.get("labels")
        if method == "dagger":  # the aggregate holds all demo transitions; count the used ones
            labels = train.get("rounds", [{}])[-1].get("train_transitions", labels)
        rows.setdefault((method, e), []).append(
            dict(seed=seed, mean=s["mean_reward"], std=s["std_reward"], lap=s.get("final_info_mean", {}).get("lap_finished"),
                 tiles=s.get("final_info_mean", {}).get("tiles_visited"),
                 n=s["episodes"], labels=labels))

def ci(xs):
    s = il.summarize(xs)
    if s["n"] < 2:
        return s["mean"], None
    return s["mean"], (s["ci95_high"] - s["ci95_low"]) / 2

lines = ["| method | label budget (episodes) | seeds | labelled transitions (mean) | mean reward over seeds | 95 % CI (over seed means) | per-seed means | lap rate | tiles |",
         "|---|---|---|---|---|---|---|---|---|"]
csv = ["method,budget_episodes,seeds,labels_mean,mean_reward,ci95_halfwidth,per_seed_means,lap_rate,mean_tiles"]
for (method, e) in sorted(rows, key=lambda k: (k[1], k[0])):
    r = rows[(method, e)]
    m, h = ci([x["mean"] for x in r])
    lab = [x["labels"] for x in r if x["labels"] is not None]
    labm = sum(lab) / len(lab) if lab else float("nan")
    lap = sum(x["lap"] or 0 for x in r) / len(r)
    tiles = sum(x["tiles"] or 0 for x in r) / len(r)
    per = " / ".join(f"{x['mean']:.0f}" for x in r)
    hs = f"± {h:.0f} [{m - h:.0f}, {m + h:.0f}]" if h is not None else "n/a (1 seed)"
    lines.append(f"| {method.upper() if method == 'bc' else 'DAgger'} | {e} | {len(r)} | {labm:.0f} | {m:.1f} | {hs} | {per} | {lap:.2f} | {tiles:.1f} |")
    csv.append(f"{method},{e},{len(r)},{labm:.0f},{m:.2f},{'' if h is None else f'{h:.2f}'},{per.replace(' / ', ';')},{lap:.3f},{tiles:.2f}")
open(os.path.join(out_dir, "results.md"), "w").write("\n".join(lines) + "\n")
open(os.path.join(out_dir, "results.csv"), "w").write("\n".join(csv) + "\n")
print("\n".join(lines))
