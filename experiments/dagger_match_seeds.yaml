# configs/dagger_match.yaml (dagger_best.yaml with a teacher capped at 90 m/s, whose braking the
# camera can see) under 5 seeds, for the bar "the pixel student matches its teacher: >= 930 with
# >= 95 % laps on at least 4 of 5 seeds" (docs/results.md).
# Locally: runner sweep experiments/dagger_match_seeds.yaml     (16-34 min per trial on 2 cores)
# On Slurm: runner sweep experiments/dagger_match_seeds.yaml --launcher slurm
base: configs/dagger_match.yaml
seeds: "0:5"
objective: stages.eval_dagger.mean_reward
direction: max
launcher:
  name: local
  cpus: 2
  mem: 4G
  time: "02:00:00"
