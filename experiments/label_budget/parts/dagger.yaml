# DAgger from BC on the first `demo_episodes` demonstration episodes, then `rounds` rounds of
# `episodes_per_round` learner-driven episodes (beta 0), every visited state labelled by the
# scripted expert, 5 epochs per round at lr 1e-4. The including section sets the three numbers.
plugin: dagger
dataset: "@demos/dataset"
val_fraction: 0.0
expert: {plugin: car_racing_pilot}
bc_epochs: 20
seeds: "2000000:2001000"
epochs: 5
learning_rate: 0.0001
eval_seeds: []
evaluate_initial: false
shift: false
