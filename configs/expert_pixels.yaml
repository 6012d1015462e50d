# The tutorial's PPO expert, reproduced faithfully: SB3 PPO("CnnPolicy") on CarRacing pixels with
# the tutorial's hyperparameters (8 envs, n_steps 512, batch 256, 10 epochs, lr 3e-4, 200k
# steps; everything else SB3's defaults). The tutorial's expert scored 347-416.
# Measured 2026-12-15 (idle 2-core machine): 334.9 +/- 205.9 (95 % CI [275.8, 394.1]) over the 50
# held-out seeds, no lap; training 12.0 min (279 timesteps/s including checkpoints).
# Checkpoint: results/expert_pixels/<run-id>/train/policy (pass it to `runner evaluate --policy`).
experiment: expert_pixels
description: Tutorial PPO CnnPolicy expert on car_racing pixels, then 50 held-out seeds
seed: 0
threads: 2
env:
  plugin: car_racing
stages: [train, eval]
train: {include: parts/ppo_pixels.yaml}   # the expert's training, shared with dagger_pixels_expert.yaml
eval:
  plugin: evaluator
  checkpoint: "@train/policy"
  seeds: "1000000:1000050"
