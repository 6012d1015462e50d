#!/bin/sh
# The label-budget study: BC vs DAgger at equal expert-label budgets, several seeds.
#   experiments/label_budget/run.sh [BUDGETS] [SEEDS] [EVAL_EPISODES]
#   e.g. experiments/label_budget/run.sh 1,2,5,10,20 0,1,2 20
# Each seed is one run of spec.yaml (a composed spec: the shared settings in parts/) with its own
# demonstration tracks (demos.seeds = 10000*s + [0, max budget)) and DAgger rollout tracks, and its
# own training seed. BUDGETS is a subset of the spec's 1,2,5,10,20: overrides list their stages and
# remove the others' sections. VALIDATE=1 prints each seed's resolved spec instead of running it.
# EXTRA="threads=1" appends overrides (e.g. on a shared machine). Then summarize.py writes results.md / results.csv from the runs' summary.json files.
set -e
here=$(dirname "$0")
budgets=${1:-1,2,5,10,20}
seeds=${2:-0,1,2}
n_eval=${3:-20}
runner=${RUNNER:-build/bin/runner}
results=${RESULTS:-results}
max=$(echo "$budgets" | tr ',' '\n' | sort -n | tail -1)
eval_seeds="1000000:$((1000000 + n_eval))"
stages="demos"
select=""
for e in 1 2 5 10 20; do
  case ",$budgets," in
    *",$e,"*) ;;
    *) select="$select ~bc_$e ~eval_bc_$e"; [ "$e" -ge 2 ] && select="$select ~dagger_$e ~eval_dagger_$e" ;;
  esac
done
for e in $(echo "$budgets" | tr ',' ' '); do
  case " 1 2 5 10 20 " in *" $e "*) ;; *) echo "run.sh: budget $e is not in spec.yaml (1,2,5,10,20)" >&2; exit 2 ;; esac
  stages="$stages,bc_$e,eval_bc_$e"
  select="$select eval_bc_$e.seeds=$eval_seeds"
  if [ "$e" -ge 2 ]; then
    stages="$stages,dagger_$e,eval_dagger_$e"
    select="$select eval_dagger_$e.seeds=$eval_seeds"
  fi
done
for s in $(echo "$seeds" | tr ',' ' '); do
  over="stages=[$stages]$select seed=$s demos.seeds=$((10000 * s)):$((10000 * s + max)) results_dir=$results ${EXTRA:-}"
  for e in $(echo "$budgets" | tr ',' ' '); do
    [ "$e" -ge 2 ] && over="$over dagger_$e.seeds=$((2000000 + 10000 * s)):$((2000000 + 10000 * s + 1000))"
  done
  if [ -n "${VALIDATE:-}" ]; then
    $runner validate "$here/spec.yaml" $over --print
    continue
  fi
  echo "== seed $s: $runner $here/spec.yaml $over"
  $runner run --run-dir "$results/label_budget/seed$s" "$here/spec.yaml" $over
done
[ -n "${VALIDATE:-}" ] && exit 0
PYTHONPATH="${PYTHONPATH:+$PYTHONPATH:}$(dirname "$runner")/../python" /usr/bin/python3 "$here/summarize.py" "$results/label_budget" "$here"
(cd "$here" && gnuplot plot.gp)   # label_budget.png from results.csv
