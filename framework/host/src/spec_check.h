// Validation-time checks that need the plugins' objects, not only their schemas: for each stage,
// the env it acts in is made once (its spaces checked) and every policy component of the stage is
// made in that env's spaces, must read an observation part the env offers, and acts once on a
// reset observation, writing exactly the env's action size. So a policy that does not fit its env
// is a spec error naming the stage key and the parts the env offers, before any stage runs.
#pragma once
#include "il/spec.h"

namespace il::detail {

// Throws SpecErrors with every problem found. Stages whose env is unknown at validation time (no
// `env` of their own and no '@' input from a stage with one, e.g. a dataset given as a path) are
// skipped; so are policies given as checkpoints.
void check_spec_spaces(const ExperimentSpec& spec, PluginRegistry& registry);

}  // namespace il::detail
