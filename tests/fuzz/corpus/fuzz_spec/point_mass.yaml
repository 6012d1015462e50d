experiment: point_mass
description: Example environment end to end (scripted expert vs a CEM-trained linear policy)
seed: 0
env:
  plugin: point_mass
  max_steps: 200
stages: [eval_expert, train, eval_trained]
eval_expert:
  plugin: evaluator
  policy: {plugin: reach_controller}
  seeds: "1000:1050"
train:
  plugin: cem
  policy: {plugin: linear}
  iterations: 15
  population: 32
  episodes: 4
eval_trained:
  plugin: evaluator
  checkpoint: "@train/policy"
  seeds: "1000:1050"
