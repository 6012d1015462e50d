// The built-in launchers (internal to il_sweep); launcher.cpp registers them by name.
#pragma once
#include <memory>

#include "il/sweep/launcher.h"

namespace il::sweep_detail {

std::unique_ptr<Launcher> make_local_launcher();  // "local": processes here, `parallel` at a time
std::unique_ptr<Launcher> make_slurm_launcher();  // "slurm": one sbatch array job

}  // namespace il::sweep_detail
