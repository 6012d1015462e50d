experiment: e
env: &e {plugin: point_mass, env: *e, a: *e, b: *e}
stages: []
