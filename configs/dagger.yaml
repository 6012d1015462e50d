# The main job. Until the CarRacing study lands (issue 5) this runs the example environment end
# to end: a scripted expert, a CEM-trained linear policy, both scored by the same evaluator.
experiment: dagger
description: Placeholder study on the example environment (point_mass)
seed: 0
env:
  plugin: point_mass
  max_steps: 200
stages: [eval_expert, train, eval_trained]
eval_expert:
  plugin: evaluator
  policy: {plugin: reach_controller}
  seeds: "1000000:1000050"
train:
  plugin: cem
  policy: {plugin: linear}
  iterations: 20
  population: 32
  episodes: 4
eval_trained:
  plugin: evaluator
  checkpoint: "@train/policy"
  seeds: "1000000:1000050"
