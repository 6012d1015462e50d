# A seconds-sized imitation example on the point-mass env: record the scripted expert, clone it
# with an MLP (behaviour cloning, libtorch), evaluate expert and clone on the same seeds.
# The installed package's smoke test (tests/package) runs it from a `dpkg -x` root.
experiment: bc_point_mass
description: Behaviour cloning of the point-mass expert with an MLP policy
seed: 0
threads: 2
env:
  plugin: point_mass
  max_steps: 100
stages: [eval_expert, demos, bc, eval_bc]
eval_expert:
  plugin: evaluator
  policy: {plugin: reach_controller}
  seeds: "1000:1020"
demos:
  plugin: collect
  policy: {plugin: reach_controller}
  seeds: "0:20"
bc:
  plugin: bc
  dataset: "@demos/dataset"
  policy: {plugin: mlp, layers: [64, 64]}
  epochs: 30
eval_bc:
  plugin: evaluator
  checkpoint: "@bc/policy"
  seeds: "1000:1020"
