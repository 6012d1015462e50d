train.population=6
%%
include: base.yaml
train: {include: cem.yaml, episodes: 1}
stages: [train]
