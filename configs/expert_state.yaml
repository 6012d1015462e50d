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
train: {include: parts/ppo_state.yaml}   # the expert's training, shared with dagger_ppo_expert.yaml
eval:
  plugin: evaluator
  checkpoint: "@train/policy"
  seeds: "1000000:1000050"
