# Random search: 6 seeded draws of CEM's hyperparameters, each under 2 seeds (12 trials).
base: configs/point_mass.yaml
overrides: [eval_expert.seeds="1000:1010", eval_trained.seeds="1000:1010", train.iterations=4]
mode: random
samples: 6
random_seed: 0
sweep:
  train.init_std: {loguniform: [0.05, 2.0]}
  train.elite_frac: {range: [0.1, 0.4]}
  train.population: [8, 16, 32]
seeds: [0, 1]
objective: stages.eval_trained.mean_reward
threads: 1
