# The DAgger study over seeds: configs/dagger.yaml under 5 seeds, for per-stage means with 95 % CIs
# (the report's settings table; every stage's figures are in the trials table).
# Locally: runner sweep experiments/dagger_seeds.yaml        (2 threads per trial: the base's `threads`)
# On Slurm: runner sweep experiments/dagger_seeds.yaml --launcher slurm   (--dry-run prints the script)
# BC epochs too: runner sweep experiments/dagger_seeds.yaml bc.epochs=5,10,20
base: configs/dagger.yaml
seeds: "0:5"
objective: stages.eval_dagger.mean_reward
direction: max
launcher:
  name: local
  cpus: 2
  mem: 4G
  time: "02:00:00"
  # partition: gpu
  # account: my_lab
  # setup: ["module load gcc/12"]      # shell lines run before the trial
  # sbatch_args: ["--exclusive"]       # extra #SBATCH lines
