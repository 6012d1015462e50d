experiment: x
stages: [s]
s: {plugin: evaluator, policy: {plugin: reach_controller}, seeds: "0:1"}
