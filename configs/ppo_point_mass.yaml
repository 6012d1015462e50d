# PPO on the example environment (SB3 MlpPolicy defaults); trains in seconds.
experiment: ppo_point_mass
description: PPO (mlp_actor_critic) on point_mass, then a deterministic evaluation
seed: 0
env:
  plugin: point_mass
  max_steps: 200
stages: [train, eval]
train:
  plugin: ppo
  policy: {plugin: mlp_actor_critic}
  total_timesteps: 60000
  n_envs: 8
  n_steps: 256
  batch_size: 256
  n_epochs: 10
  learning_rate: 0.001
eval:
  plugin: evaluator
  checkpoint: "@train/policy"
  seeds: "1000:1050"
