# The DAgger study over seeds: the same experiment under 5 seeds, for means with 95 % CIs.
# Locally: runner sweep experiments/dagger_seeds.yaml
# On Slurm: runner sweep experiments/dagger_seeds.yaml --launcher slurm   (--dry-run prints the script)
base: configs/dagger.yaml
seeds: "0:5"
objective: stages.eval_trained.mean_reward
direction: max
threads: 2
launcher:
  name: local
  cpus: 2
  mem: 4G
  time: "01:00:00"
  # partition: gpu
  # account: my_lab
  # setup: ["module load gcc/12"]      # shell lines run before the trial
  # sbatch_args: ["--exclusive"]       # extra #SBATCH lines
