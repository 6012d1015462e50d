# A stranger's study on their own env, expert and algorithm (tests/stranger_study): the coach's
# demonstrations, a behaviour clone (the framework's bc with an MLP), the stranger's aggregating
# learner, each evaluated on the same seeds, and the report comparing them under the stranger's
# own role names.
experiment: stranger_study
seed: 0
threads: 2
env: {plugin: cart_reach, max_steps: 80}
stages: [eval_coach, demos, clone, eval_clone, aggregate, eval_aggregate, report]
compare: {coach: eval_coach, clone: eval_clone, aggregated: eval_aggregate}
eval_coach: {plugin: evaluator, policy: {plugin: cart_coach}, seeds: "500:516"}
demos: {plugin: collect, policy: {plugin: cart_coach}, seeds: "0:8"}
clone:
  plugin: bc
  dataset: "@demos/dataset"
  policy: {plugin: mlp, observation: kinematics, layers: [32]}
  epochs: 10
eval_clone: {plugin: evaluator, checkpoint: "@clone/policy", seeds: "500:516"}
aggregate:
  plugin: ridge_dagger
  dataset: "@demos/dataset"
  expert: {plugin: cart_coach}
  policy: {plugin: linear, observation: kinematics}
  rounds: 3
eval_aggregate: {plugin: evaluator, checkpoint: "@aggregate/policy", seeds: "500:516"}
report: {plugin: report}
