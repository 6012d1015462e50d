# A minute-sized version of configs/dagger.yaml for the end-to-end test (tests/imitation):
# the same stages on car_racing with the scripted privileged expert, but 6 demo episodes of at
# most 60 steps, 2 epochs, 2 DAgger rounds of 2 episodes and 3-episode evaluations.
experiment: dagger_mini
description: Smoke-sized imitation study (car_racing, car_racing_pilot expert, tiny budgets)
seed: 0
threads: 2
env:
  plugin: car_racing
  max_episode_steps: 60
stages: [eval_expert, demos, bc, eval_bc, shift_bc, dagger, eval_dagger]
compare: {expert: eval_expert, bc: eval_bc, dagger: eval_dagger}  # the roles `runner report` compares
report_sections: [{plugin: imitation_report}]  # the study's sections (docs/report.md)
eval_expert:
  plugin: evaluator
  policy: {plugin: car_racing_pilot}
  seeds: "1000000:1000003"
demos:
  plugin: collect
  policy: {plugin: car_racing_pilot}
  seeds: "0:6"
bc:
  plugin: bc
  dataset: "@demos/dataset"
  policy: {plugin: cnn}
  epochs: 2
  val_fraction: 0.34
  bench_batches: 5
eval_bc:
  plugin: evaluator
  checkpoint: "@bc/policy"
  seeds: "1000000:1000003"
shift_bc:
  plugin: shift
  checkpoint: "@bc/policy"
  dataset: "@demos/dataset"
  val_fraction: 0.34
  expert: {plugin: car_racing_pilot}
  seeds: "3000000:3000002"
dagger:
  plugin: dagger
  dataset: "@demos/dataset"
  checkpoint: "@bc/policy"
  expert: {plugin: car_racing_pilot}
  val_fraction: 0.34
  rounds: 2
  episodes_per_round: 2
  epochs: 1
  eval_seeds: "1000000:1000003"
  shift_seeds: "3000000:3000002"
  evaluate_initial: false
  save_dataset: true
  reserve_episode_steps: 60
eval_dagger:
  plugin: evaluator
  checkpoint: "@dagger/policy"
  seeds: "1000000:1000003"
