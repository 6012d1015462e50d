# The study of configs/dagger.yaml, tuned for a pixel student that matches its privileged teacher
# (issue 17's bar: >= 930 mean over the 50 held-out tracks with >= 95 % laps completed).
# Everything but the DAgger stage is dagger.yaml's (`runner validate --print` shows the merged
# spec). What differs, and why:
# - 8 rounds instead of 5 (80 learner-driven episodes labelled by the expert instead of 50): the
#   five-seed curves of dagger.yaml still move from round to round at round 5.
# - lr_decay 0.8: round i retrains at 1e-4 * 0.8^(i-1), so late rounds refine instead of
#   undoing what earlier rounds learnt.
# - select_seeds: after every round the learner drives 10 validation tracks (4000000:4000010,
#   disjoint from the 50 held-out test tracks and every training seed) and the round that scores
#   best there becomes the policy. Rounds are uneven (dagger.yaml seed 1: 858 / 928 / 929 / 899 /
#   886 on 10 tracks) and the held-out imitation loss does not follow the reward, so the reward on
#   separate tracks is what picks the round; picking on the test tracks would leak.
# Measured 2026-12-21 (docs/results.md), seeds 0-4: 913.0 / 932.5 / 934.4 / 913.5 / 934.1 (84-100 %
# laps), 925.5 on average against dagger.yaml's 916.9; the bar is met on 3 of 5 seeds. The rounds
# reach 927-933 on 10 test tracks from round 3-4 on; 10 validation tracks pick among them by luck.
include: dagger.yaml
experiment: dagger_best
description: CarRacing imitation study tuned for the student to match its teacher - 8 DAgger rounds, decaying learning rate, round chosen on validation tracks
dagger:
  rounds: 8
  seeds: "2000000:2000080"
  lr_decay: 0.8
  select_seeds: "4000000:4000010"
