# The tuned study over seeds: configs/dagger_best.yaml (8 DAgger rounds, decaying learning rate,
# the round chosen on validation tracks) under 5 seeds, for the bar "the pixel student matches its
# teacher: >= 930 with >= 95 % laps on at least 4 of 5 seeds" (docs/results.md).
# Locally: runner sweep experiments/dagger_best_seeds.yaml     (~25 min per trial on 2 cores)
# On Slurm: runner sweep experiments/dagger_best_seeds.yaml --launcher slurm
base: configs/dagger_best.yaml
seeds: "0:5"
objective: stages.eval_dagger.mean_reward
direction: max
launcher:
  name: local
  cpus: 2
  mem: 4G
  time: "02:00:00"
