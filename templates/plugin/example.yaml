# The template's plugins in a study: runner example.yaml --plugin-path build
experiment: my_study
env: {plugin: my_env}
stages: [run, evaluate]
compare: {expert: evaluate}
run: {plugin: my_algorithm, policy: {plugin: my_expert}}
evaluate: {plugin: evaluator, checkpoint: "@run/policy", seeds: "100:110"}
