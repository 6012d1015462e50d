# The privileged expert: PPO on car_racing's `state` observation (35 floats: speeds, wheel spins,
# steering, lateral offset, heading error, 10 centre-line points ahead in the car frame, ...),
# Learning-by-Cheating style. Target: mean reward >= 930 over the 50 held-out seeds below (the
# scripted pilot's level), trained in <= 15 minutes on the 2-core machine. 6.6 M steps, 3x the
# shared part's 2.2 M: 930.6 +/- 20.4 (84 % laps) in 11.8 min, seed 0, 2026-12-21 (docs/results.md);
# with 2.2 M steps it was 916.4 in 4.6 min.
# Checkpoint: results/expert_state/<run-id>/train/policy (pass it to `runner evaluate --policy`).
experiment: expert_state
description: PPO (mlp_actor_critic) on car_racing state, then 50 held-out seeds
seed: 0
threads: 2
env:
  plugin: car_racing
stages: [train, eval]
# The expert's training, shared with dagger_ppo_expert.yaml (which keeps the part's 2.2 M steps:
# its published study was measured with that expert), trained 3x longer here.
train: {include: parts/ppo_state.yaml, total_timesteps: 6600000}
eval:
  plugin: evaluator
  checkpoint: "@train/policy"
  seeds: "1000000:1000050"
