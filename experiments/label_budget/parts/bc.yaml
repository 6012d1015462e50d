# BC on the first `episodes` demonstration episodes (the including section sets it): 20 epochs,
# batch 64, lr 3e-4, no validation split.
plugin: bc
dataset: "@demos/dataset"
val_fraction: 0.0
epochs: 20
