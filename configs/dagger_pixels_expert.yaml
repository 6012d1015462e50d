# The study of configs/dagger.yaml with the tutorial's expert instead of the privileged scripted
# one: SB3-style PPO CnnPolicy trained on car_racing `pixels` with the tutorial's hyperparameters
# (configs/expert_pixels.yaml: 200k steps, 8 envs, n_steps 512, batch 256, 10 epochs, lr 3e-4;
# the tutorial's expert scored 347-416). Everything after the expert is the same as dagger.yaml:
# demos, BC, the shift diagnostic and DAgger, with the PPO policy as demonstrator and labeller
# (it reads the same `pixels` as the learner). The PPO training takes ~12 min on the idle 2-core
# machine (configs/expert_pixels.yaml: 335 +/- 206); `cache: true` on the expert stage reuses an identical earlier
# training run (the framework's stage cache, results/.cache/).
experiment: dagger_pixels_expert
description: CarRacing imitation study with the tutorial's pixel PPO expert
seed: 0
threads: 2
env:
  plugin: car_racing
stages: [train_expert, eval_expert, demos, bc, eval_bc, shift_bc, dagger, eval_dagger]

train_expert:
  plugin: ppo
  cache: true
  policy: {plugin: cnn_actor_critic, observation: pixels}
  total_timesteps: 200000
  n_envs: 8
  n_steps: 512
  batch_size: 256
  n_epochs: 10
  learning_rate: 0.0003
  torch_threads: 2
  checkpoint_every: 5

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
