// Launchers run (or submit) a prepared sweep's trials. They are classes in the sweep library with a
// registry by name (built in: "local", "slurm"), not plugins: the plugin ABI is for environments,
// policies, algorithms and evaluators.
#pragma once
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "il/sweep/sweep.h"

namespace il {

class Launcher {
 public:
  virtual ~Launcher() = default;
  // Runs (or submits) the trials with the given indices; returns a process exit code.
  virtual int launch(Sweep& sweep, const std::vector<int>& trials, const SweepOptions& opt) = 0;
};
using LauncherFactory = std::function<std::unique_ptr<Launcher>()>;
void register_launcher(const std::string& name, LauncherFactory factory);
std::unique_ptr<Launcher> make_launcher(const std::string& name);  // throws with the known names
std::vector<std::string> launcher_names();

// The Slurm array-job script for the given trial indices (exposed for tests and --dry-run).
std::string slurm_script(const Sweep& sweep, const std::vector<int>& trials, const SweepOptions& opt);
// "0-3,7,9-10" (optionally "%N" throttled by the caller).
std::string slurm_array_ranges(const std::vector<int>& indices);

}  // namespace il
