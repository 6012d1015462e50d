experiment: x
stages: [s]
s: {plugin: evaluator, policy: {plugin: reach_controller}, [a]: 1}
