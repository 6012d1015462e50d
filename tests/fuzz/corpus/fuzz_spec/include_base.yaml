include: base.yaml
experiment: composed
train: {iterations: 3}
