# A small sweep of the example experiment (runs in a few seconds): CEM iterations x initial std,
# three seeds each. Run: runner sweep experiments/point_mass_sweep.yaml   (re-run to resume)
# Report: results/point_mass/sweep-point_mass_sweep-<hash>/report/report.md
base: configs/point_mass.yaml
description: CEM budget and exploration on point_mass
overrides: [eval_expert.seeds="1000:1010", eval_trained.seeds="1000:1010"]
sweep:
  train.iterations: [3, 8]
  train.init_std: {range: [0.1, 1.0], num: 2}
seeds: [0, 1, 2]
mode: grid
objective: stages.eval_trained.mean_reward
direction: max
threads: 1          # per trial; parallel defaults to cores / threads
launcher:
  name: local       # or slurm (runner sweep ... --launcher slurm [--dry-run])
  cpus: 1
  mem: 1G
  time: "00:10:00"
