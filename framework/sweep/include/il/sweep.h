// Hyperparameter sweeps (the runner's `runner sweep`; not part of the plugin SDK): the spec
// grammar, the manifest, a prepared sweep and its trials, the launchers. See docs/sweeps.md.
#pragma once
#include "il/sweep/launcher.h"
#include "il/sweep/manifest.h"
#include "il/sweep/spec.h"
#include "il/sweep/sweep.h"
