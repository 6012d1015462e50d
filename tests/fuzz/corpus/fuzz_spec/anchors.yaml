experiment: e
env: &e {plugin: point_mass, max_steps: 10}
stages: [t, v]
t: {plugin: cem, policy: {plugin: linear}, env: *e, iterations: 1}
v: {plugin: evaluator, checkpoint: "@t/policy", seeds: "0:2", env: {<<: *e, max_steps: 5}}
