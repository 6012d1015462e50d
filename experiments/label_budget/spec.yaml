# BC vs DAgger at equal budgets of expert-labelled episodes (README.md). For a budget of E:
# bc_E trains on the first E demo episodes; dagger_E starts from BC on d = ceil(E/2) of them and
# spends the other E - d in R = min(5, E - d) rounds of (E - d) / R learner-driven episodes
# (E = 1 has no DAgger counterpart). The shared settings are in parts/; each stage below holds only
# its budget. run.sh runs a subset of budgets (the others removed by overrides) per seed.
experiment: label_budget
description: BC vs DAgger as a function of expert-labelled episodes (car_racing, car_racing_pilot expert)
seed: 0
threads: 2
env:
  plugin: car_racing
stages: [demos, bc_1, eval_bc_1, bc_2, eval_bc_2, dagger_2, eval_dagger_2, bc_5, eval_bc_5, dagger_5, eval_dagger_5,
         bc_10, eval_bc_10, dagger_10, eval_dagger_10, bc_20, eval_bc_20, dagger_20, eval_dagger_20]
demos:
  plugin: collect
  policy: {plugin: car_racing_pilot}
  seeds: "0:20"   # the largest budget

bc_1: {include: parts/bc.yaml, episodes: 1}
eval_bc_1: {include: parts/eval.yaml, checkpoint: "@bc_1/policy"}

bc_2: {include: parts/bc.yaml, episodes: 2}
eval_bc_2: {include: parts/eval.yaml, checkpoint: "@bc_2/policy"}
dagger_2: {include: parts/dagger.yaml, demo_episodes: 1, rounds: 1, episodes_per_round: 1}
eval_dagger_2: {include: parts/eval.yaml, checkpoint: "@dagger_2/policy"}

bc_5: {include: parts/bc.yaml, episodes: 5}
eval_bc_5: {include: parts/eval.yaml, checkpoint: "@bc_5/policy"}
dagger_5: {include: parts/dagger.yaml, demo_episodes: 3, rounds: 2, episodes_per_round: 1}
eval_dagger_5: {include: parts/eval.yaml, checkpoint: "@dagger_5/policy"}

bc_10: {include: parts/bc.yaml, episodes: 10}
eval_bc_10: {include: parts/eval.yaml, checkpoint: "@bc_10/policy"}
dagger_10: {include: parts/dagger.yaml, demo_episodes: 5, rounds: 5, episodes_per_round: 1}
eval_dagger_10: {include: parts/eval.yaml, checkpoint: "@dagger_10/policy"}

bc_20: {include: parts/bc.yaml, episodes: 20}
eval_bc_20: {include: parts/eval.yaml, checkpoint: "@bc_20/policy"}
dagger_20: {include: parts/dagger.yaml, demo_episodes: 10, rounds: 5, episodes_per_round: 2}
eval_dagger_20: {include: parts/eval.yaml, checkpoint: "@dagger_20/policy"}
