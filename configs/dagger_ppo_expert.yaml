# The study of configs/dagger.yaml with a PPO-trained expert: PPO privileged expert ->
# demonstrations -> BC -> DAgger, every policy scored by the same evaluator on the same 50 held-out
# seeds (1000000:1000050, disjoint from every training, demo, DAgger and diagnostic seed).
# `runner configs/dagger_ppo_expert.yaml`, ~20 min on the 2-core machine; the outputs are those
# of dagger.yaml. Everything but the expert is dagger.yaml's (`runner validate --print` shows the
# merged spec; docs/specs.md has the merge rule).
#
# EXPERT: PPO on car_racing's privileged `state` vector (configs/parts/ppo_state.yaml, the
# hyperparameters of configs/expert_state.yaml), Learning-by-Cheating style: the teacher sees
# ground truth, the student (the tutorial's `cnn`) sees pixels. `cache: true`: the first run
# trains it (4.6 min on the idle 2-core machine); later runs with the same expert spec and seed
# reuse it from results/.cache. 916 +/- 34 over the 50 held-out seeds when tuned; its training
# tracks come from 64-bit hashed seeds (mix_seed), never the small held-out ones.
# Measured 2026-12-15 (seed 0): expert 910.3, BC 904.9, DAgger 914.1: BC clones this expert
# almost perfectly at the tutorial's 50 demonstrations; configs/dagger.yaml (scripted expert)
# is where the distribution shift costs BC.
include: [dagger.yaml, parts/trained_expert.yaml]
experiment: dagger_ppo_expert
description: CarRacing imitation study - PPO privileged expert, BC, DAgger, shift diagnostic
train_expert: {include: parts/ppo_state.yaml, cache: true}
