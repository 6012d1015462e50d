# A stage section, not a spec: PPO (mlp_actor_critic) on car_racing's privileged `state` vector,
# the expert of configs/expert_state.yaml and configs/dagger_ppo_expert.yaml (included there as
# `train: {include: parts/ppo_state.yaml}`). Keep in step with plugins/ppo/ppo_bench.cpp.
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
