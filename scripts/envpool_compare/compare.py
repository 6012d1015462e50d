#!/usr/bin/python3
"""Our CarRacing against EnvPool's on this machine, interleaved: medians and ratios.

    compare.py --runner build/bin/runner --envpool /tmp/envpool_bench/envpool_car_racing_bench [--rounds 5]

Each round runs, one after the other, `runner bench car_racing --envs 1 --threads 1` and the
EnvPool harness (README.md here) on the same workloads: pixels and state, each with the drive and
the uniform action bank. Machines of this kind change speed from minute to minute, so the two are
interleaved and each figure is the median over rounds of that round's pair ratio.
"""
import argparse
import json
import statistics
import subprocess
import sys

# (obs, actions, steps, resets): runner bench's defaults (20,000 steps, 200 resets), with more
# state-only resets and steps, which take ~0.1 ms and ~5 us each.
WORKLOADS = [("pixels", "drive", 20000, 200), ("pixels", "uniform", 20000, 200),
             ("state", "drive", 100000, 2000), ("state", "uniform", 100000, 2000)]


def run(cmd):
    out = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout
    return json.loads(out.strip().splitlines()[-1])


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--runner", required=True)
    ap.add_argument("--envpool", required=True, help="the envpool_car_racing_bench executable")
    ap.add_argument("--rounds", type=int, default=5)
    a = ap.parse_args()
    rows = {w[:2]: {"ours": [], "envpool": [], "ours_reset": [], "envpool_reset": []} for w in WORKLOADS}
    for r in range(a.rounds):
        for obs, actions, steps, resets in WORKLOADS:
            common = ["--steps", str(steps), "--resets", str(resets)]
            ours = run([a.runner, "bench", "car_racing", "--obs", obs, "--envs", "1", "--threads", "1",
                        "--actions", actions] + common)
            theirs = run([a.envpool, "--obs", obs, "--actions", actions] + common)
            row = rows[(obs, actions)]
            row["ours"].append(ours["steps_per_s"])
            row["envpool"].append(theirs["steps_per_s"])
            row["ours_reset"].append(ours["reset_ms"])
            row["envpool_reset"].append(theirs["reset_ms"])
        print(f"round {r + 1}/{a.rounds} done", file=sys.stderr)
    print("| workload | ours steps/s | EnvPool steps/s | ratio | ours reset (ms) | EnvPool reset (ms) | reset ratio |")
    print("|---|---:|---:|---:|---:|---:|---:|")
    for (obs, actions), row in rows.items():
        med = statistics.median
        ratio = med([o / e for o, e in zip(row["ours"], row["envpool"])])
        rratio = med([o / e for o, e in zip(row["ours_reset"], row["envpool_reset"])])
        print(f"| {obs}, {actions} | {med(row['ours']):,.0f} | {med(row['envpool']):,.0f} | {ratio:.2f}x "
              f"| {med(row['ours_reset']):.3f} | {med(row['envpool_reset']):.3f} | {rratio:.2f}x |")
    json.dump({f"{o},{ac}": v for (o, ac), v in rows.items()}, sys.stderr)
    print(file=sys.stderr)


if __name__ == "__main__":
    main()
