# The study of configs/dagger.yaml with a PPO-trained expert: PPO privileged expert ->
# demonstrations -> BC -> DAgger, every policy scored by the same evaluator on the same 50 held-out
# seeds (1000000:1000050, disjoint from every training, demo, DAgger and diagnostic seed).
# `runner configs/dagger_ppo_expert.yaml`, ~20 min on the 2-core machine;
# results/dagger/<run-id>/summary.json has per stage: mean_reward, std_reward, ci95_low/high,
# mean_tiles, lap_rate (eval stages), the shift diagnostic (shift_bc, and per DAgger round in
# dagger/curve.json) and wall times; report.md / report.html answer the question.
#
# EXPERT: PPO on car_racing's privileged `state` vector (configs/expert_state.yaml, same
# hyperparameters), Learning-by-Cheating style: the teacher sees ground truth, the student
# (the tutorial's `cnn`) sees pixels. `cache: true`: the first run trains it (4.6 min on the idle
# 2-core machine); later runs with the same expert spec and seed reuse it from results/.cache.
# Measured 2026-12-15 (seed 0): expert 910.3, BC 904.9, DAgger 914.1: BC clones this expert
# almost perfectly at the tutorial's 50 demonstrations; configs/dagger.yaml (scripted expert)
# is where the distribution shift costs BC.
experiment: dagger_ppo_expert
description: CarRacing imitation study - PPO privileged expert, BC, DAgger, shift diagnostic
seed: 0
threads: 2
env:
  plugin: car_racing
stages: [train_expert, eval_expert, demos, bc, eval_bc, shift_bc, dagger, eval_dagger, report]

# PPO on `state` (configs/expert_state.yaml): 916 +/- 34 over the 50 held-out seeds when tuned.
# Its training tracks come from 64-bit hashed seeds (mix_seed), never the small held-out ones.
train_expert:
  plugin: ppo
  cache: true
  policy:
    plugin: mlp_actor_critic
    observation: state
    pi_layers: [128, 128]
    vf_layers: [128, 128]
    log_std_init: -1.0
    normalize_observations: true
  total_timesteps: 2200000
  n_envs: 16
  n_steps: 256
  batch_size: 512
  n_epochs: 10
  learning_rate: 0.0003
  lr_schedule: linear
  normalize_reward: true
  torch_threads: 1
  checkpoint_every: 10

eval_expert:
  plugin: evaluator
  checkpoint: "@train_expert/policy"
  seeds: "1000000:1000050"

# Tutorial: 50 expert episodes (~32k transitions with this expert: its laps take ~640 steps).
demos:
  plugin: collect
  checkpoint: "@train_expert/policy"
  seeds: "0:50"

# Tutorial BC: 20 epochs, batch 64, Adam 3e-4. 10 % of the episodes (the last 5) are held out:
# the validation loss per epoch and the expert-state half of the shift diagnostic.
bc:
  plugin: bc
  dataset: "@demos/dataset"
  policy: {plugin: cnn}
  epochs: 20
  batch_size: 64
  learning_rate: 0.0003
  val_fraction: 0.1
  keep_best: false      # the tutorial keeps the last epoch
  bench_batches: 60     # raw libtorch loop vs data pipeline throughput (summary: bc.bench)

eval_bc:
  plugin: evaluator
  checkpoint: "@bc/policy"
  seeds: "1000000:1000050"

# Imitation loss of BC on the held-out expert states vs on the states BC itself visits.
shift_bc:
  plugin: shift
  checkpoint: "@bc/policy"
  dataset: "@demos/dataset"
  val_fraction: 0.1
  expert_checkpoint: "@train_expert/policy"
  seeds: "3000000:3000005"

# Tutorial DAgger: 5 rounds x 10 episodes, 5 epochs per round at lr 1e-4, warm start from BC,
# beta = 0 (constant: the learner always drives; the expert only labels). Each round retrains on
# the whole aggregate (demos + all rounds). After each round: evaluation on the first 10 of the
# held-out seeds (the learning curve; the full 50 are the eval_dagger stage) and the shift
# diagnostic on 5 learner-driven episodes.
dagger:
  plugin: dagger
  dataset: "@demos/dataset"
  checkpoint: "@bc/policy"
  expert_checkpoint: "@train_expert/policy"
  rounds: 5
  episodes_per_round: 10
  seeds: "2000000:2000050"
  beta_schedule: constant
  beta: 0.0
  epochs: 5
  learning_rate: 0.0001
  batch_size: 64
  warm_start: true
  val_fraction: 0.1
  eval_seeds: "1000000:1000010"
  evaluate_initial: false   # round 0 is BC: eval_bc and shift_bc report it on all 50 seeds
  shift_seeds: "3000000:3000005"

eval_dagger:
  plugin: evaluator
  checkpoint: "@dagger/policy"
  seeds: "1000000:1000050"

# report.md, report.html and report/ (plots, tables, expert | BC | DAgger video) in the run directory;
# re-made any time with `runner report RUN_DIR` (docs/report.md).
report:
  plugin: report
