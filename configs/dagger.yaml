# The study: privileged expert -> demonstrations -> BC -> DAgger, every policy scored
# by the same evaluator on the same 50 held-out seeds (1000000:1000050, disjoint from every demo,
# DAgger and diagnostic seed). `runner configs/dagger.yaml`, ~15 min on the 2-core machine;
# results/dagger/<run-id>/summary.json has per stage: mean_reward, std_reward, ci95_low/high,
# episode_metrics (eval stages: tiles visited, lap completion), the shift diagnostic (shift_bc,
# and per DAgger round in dagger/curve.json) and wall times; report.md / report.html answer the
# question.
#
# EXPERT: the scripted privileged controller `car_racing_pilot` (reads `state`: minimum-curvature
# line, pure pursuit, speed profile from curvature and braking distance): 935.7 +/- 5.7 on the 50
# held-out seeds, every lap completed in ~640 steps, deterministic, no training. It is the
# strongest expert we have and, driving at the grip limit on look-ahead the camera barely shows,
# the hard one to imitate from pixels: the setting where BC's errors compound.
# configs/dagger_ppo_expert.yaml is the same study with a PPO-trained state expert (910, laps
# ~720 steps): its smoother, slower driving is cloned almost perfectly by BC at this data size
# (see the README's results), so that study shows little difference between BC and DAgger.
#
# The learner is the tutorial's `cnn` on `pixels`; the expert labels from `state` (privileged).
experiment: dagger
description: CarRacing imitation study - scripted privileged expert (car_racing_pilot), BC, DAgger, shift diagnostic
seed: 0
threads: 2
env:
  plugin: car_racing
stages: [eval_expert, demos, bc, eval_bc, shift_bc, dagger, eval_dagger, report]
# The roles the report compares (its answer, tables, plots and video), and the report plugin that
# adds the study's sections (the answer, shift, DAgger curve, video); docs/report.md.
compare: {expert: eval_expert, bc: eval_bc, dagger: eval_dagger}
report_sections: [{plugin: imitation_report}]

eval_expert:
  plugin: evaluator
  policy: {plugin: car_racing_pilot}
  seeds: "1000000:1000050"

# Tutorial: 50 expert episodes (~32k transitions with this expert: its laps take ~640 steps).
demos:
  plugin: collect
  policy: {plugin: car_racing_pilot}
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

# Evaluations step 10 env copies instead of the default 8: 10 episodes (each DAgger round's
# evaluation) then run in one wave instead of 8 + 2, and 50 in five. Their numbers are batch 8's:
# on 2 threads the cnn policy gives each row the same bits at any batch of 2-12 (oneDNN's
# convolutions, OpenBLAS's Haswell sgemm; `runner evaluate --parallel 8|10|12` writes the same
# JSON), and an evaluation's results are kept by seed. The collections keep 8: they store episodes
# in the order they end, which the number of copies changes.
eval_bc:
  plugin: evaluator
  checkpoint: "@bc/policy"
  seeds: "1000000:1000050"
  parallel_envs: 10

# Imitation loss of BC on the held-out expert states vs on the states BC itself visits.
shift_bc:
  plugin: shift
  checkpoint: "@bc/policy"
  dataset: "@demos/dataset"
  val_fraction: 0.1
  expert: {plugin: car_racing_pilot}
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
  expert: {plugin: car_racing_pilot}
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
  eval_parallel_envs: 10

eval_dagger:
  plugin: evaluator
  checkpoint: "@dagger/policy"
  seeds: "1000000:1000050"
  parallel_envs: 10

# report.md, report.html and report/ (plots, tables, expert | BC | DAgger video) in the run directory;
# re-made any time with `runner report RUN_DIR` (docs/report.md).
report:
  plugin: report
