experiment: cr
seed: 1
threads: 1
results_dir: out
logging: [jsonl, csv]
env: {plugin: car_racing, max_episode_steps: 60}
stages: [eval_expert, demos]
eval_expert: {plugin: evaluator, policy: {plugin: car_racing_pilot}, seeds: "10:13"}
demos: {plugin: collect, policy: {plugin: car_racing_pilot}, seeds: [0, 1, 2], cache: true}
