# The study of configs/dagger.yaml with the tutorial's expert instead of the privileged scripted
# one: SB3-style PPO CnnPolicy trained on car_racing `pixels` with the tutorial's hyperparameters
# (configs/parts/ppo_pixels.yaml, as configs/expert_pixels.yaml: 200k steps, 8 envs, n_steps 512,
# batch 256, 10 epochs, lr 3e-4; the tutorial's expert scored 347-416). Everything after the
# expert is the same as dagger.yaml (it is included): demos, BC, the shift diagnostic and DAgger,
# with the PPO policy as demonstrator and labeller (it reads the same `pixels` as the learner);
# no report stage. The PPO training takes ~12 min on the idle 2-core machine
# (configs/expert_pixels.yaml: 335 +/- 206); `cache: true` on the expert stage reuses an identical
# earlier training run (the framework's stage cache, results/.cache/).
include: [dagger.yaml, parts/trained_expert.yaml]
experiment: dagger_pixels_expert
description: CarRacing imitation study with the tutorial's pixel PPO expert
stages: [train_expert, eval_expert, demos, bc, eval_bc, shift_bc, dagger, eval_dagger]
report: null   # dagger.yaml's report stage is not run here
train_expert: {include: parts/ppo_pixels.yaml, cache: true}
