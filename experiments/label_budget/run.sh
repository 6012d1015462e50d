#!/bin/sh
# The label-budget study: BC vs DAgger at equal expert-label budgets, several seeds.
#   experiments/label_budget/run.sh [BUDGETS] [SEEDS] [EVAL_EPISODES]
#   e.g. experiments/label_budget/run.sh 1,2,5,10,20 0,1,2 20
# Each seed is one run of the generated spec (spec.yaml) with its own demonstration tracks
# (demos.seeds = 10000*s + [0, max budget)) and DAgger rollout tracks, and its own training seed.
# EXTRA="threads=1" appends overrides (e.g. on a shared machine). Then summarize.py writes results.md / results.csv from the runs' summary.json files.
set -e
here=$(dirname "$0")
budgets=${1:-1,2,5,10,20}
seeds=${2:-0,1,2}
n_eval=${3:-20}
runner=${RUNNER:-build/bin/runner}
results=${RESULTS:-results}
python3 "$here/make_spec.py" "$budgets" "$n_eval" > "$here/spec.yaml"
max=$(echo "$budgets" | tr ',' '\n' | sort -n | tail -1)
for s in $(echo "$seeds" | tr ',' ' '); do
  over="seed=$s demos.seeds=$((10000 * s)):$((10000 * s + max)) results_dir=$results ${EXTRA:-}"
  for e in $(echo "$budgets" | tr ',' ' '); do
    [ "$e" -ge 2 ] && over="$over dagger_$e.seeds=$((2000000 + 10000 * s)):$((2000000 + 10000 * s + 1000))"
  done
  echo "== seed $s: $runner $here/spec.yaml $over"
  $runner run --run-dir "$results/label_budget/seed$s" "$here/spec.yaml" $over
done
PYTHONPATH="${PYTHONPATH:+$PYTHONPATH:}$(dirname "$runner")/../python" /usr/bin/python3 "$here/summarize.py" "$results/label_budget" "$here"
(cd "$here" && gnuplot plot.gp)   # label_budget.png from results.csv
