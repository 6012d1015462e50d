experiment: "bad name/x"
seed: -1
env: {plugin: point_mas, max_steps: "x"}
stages: [a, a, b]
a: {plugin: cem, iterationz: 3, policy: {plugin: linear}}
b: {plugin: evaluator, checkpoint: "@c/policy", seeds: "5:1"}
