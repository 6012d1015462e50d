experiment: x
{a: b}: 1
stages: []
