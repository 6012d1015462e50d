# The privileged expert: PPO on car_racing's `state` observation (35 floats: speeds, wheel spins,
# steering, lateral offset, heading error, 10 centre-line points ahead in the car frame, ...),
# Learning-by-Cheating style. Target: mean reward >= 900 over the 50 held-out seeds below,
# trained in <= 15 minutes on the 2-core machine.
# Checkpoint: results/expert_state/<run-id>/train/policy (pass it to `runner evaluate --policy`).
experiment: expert_state
description: PPO (mlp_actor_critic) on car_racing state, then 50 held-out seeds
seed: 0
threads: 2
env:
  plugin: car_racing
stages: [train, eval]
train:
  plugin: ppo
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
eval:
  plugin: evaluator
  checkpoint: "@train/policy"
  seeds: "1000000:1000050"
