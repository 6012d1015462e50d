// Hyperparameter sweeps: a base experiment spec, swept keys and seeds; every trial is one run of
// the base spec with its overrides, executed as a separate `runner run` process in its own run
// directory under one sweep directory. See docs/sweeps.md for the full format.
//
//   # experiments/point_mass_sweep.yaml
//   base: configs/point_mass.yaml        # relative to the current directory, else to this file
//   overrides: [eval_expert.seeds="1000:1010"]   # applied to every trial (command-line syntax)
//   sweep:
//     train.iterations: [5, 10]                  # a list of values (grid dimension)
//     train.population: {range: [8, 32], num: 3} # linspace, both ends included (ints stay ints)
//     train.init_std: {range: [0.1, 1.0], samples: 3, log: true}  # 3 seeded draws, fixed per sweep
//     train.elite_frac: {range: [0.1, 0.3]}      # continuous: only with mode: random
//   seeds: [0, 1, 2]                              # or "0:3"; crossed with every setting (innermost)
//   mode: grid                                    # grid (cross product) | random (`samples` draws)
//   samples: 8  random_seed: 0                    # random mode
//   objective: stages.eval_trained.mean_reward    # a path into each trial's summary.json
//   direction: max                                # max | min
//   parallel: 2                                   # local launcher; default cores / trial threads
//   threads: 1                                    # threads per trial when the base spec sets none
//   launcher: {name: slurm, cpus: 2, mem: 4G, time: "01:00:00", partition: debug}
//
// Command line (Hydra multirun style): `runner sweep configs/dagger.yaml train.iterations=5,10,20
// seed=0,1,2`; values with top-level commas, choice(a,b), range(a,b[,step]) (stop excluded, as in
// Hydra), uniform(a,b), loguniform(a,b), randint(a,b) are swept, anything else is a fixed override.
//
// Sweep directory: <results_dir>/<experiment>/sweep-<name>-<hash>/ (the hash covers the base spec
// text and the trial list, so re-running the same sweep resumes it) holding sweep.json (the
// manifest, written atomically under a lock), trial_<K>/ (a normal run directory, plus runner.out
// with the trial process's output), report/ and, for Slurm, sweep.sbatch and slurm/.
//
// Launchers are classes in the framework with a registry by name ("local", "slurm"); they are not
// plugins (the plugin ABI is for environments, policies, algorithms and evaluators).
#pragma once
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace il {

namespace fs = std::filesystem;
class PluginRegistry;

struct SweepTrial {
  int index = 0;
  std::vector<std::string> overrides;         // the swept overrides, "key=value" (seed last)
  std::map<std::string, std::string> params;  // key -> value text, for reports
};

struct SweepDimension {
  std::string key;
  std::vector<std::string> values;  // finite dimension: the value texts
  // Continuous dimension (values empty): draws from [lo, hi], log-uniform if log, integer if integer.
  double lo = 0, hi = 0;
  bool log = false, integer = false;
  bool continuous() const { return values.empty(); }
};

struct SweepSpec {
  std::string file;                  // the sweep spec (or the experiment spec of a CLI sweep)
  fs::path base;                     // the experiment spec, absolute
  std::string name;                  // sweep name (the spec file's stem)
  std::vector<std::string> fixed;    // overrides applied to every trial (before the swept ones)
  std::vector<SweepDimension> dims;  // swept keys in order (seeds not included)
  std::vector<int64_t> seeds;        // empty: the base spec's seed
  std::string mode = "grid";         // grid | random
  int64_t samples = 0;               // random mode: number of draws
  uint64_t random_seed = 0;
  std::string objective = "stages.eval_trained.mean_reward";
  std::string direction = "max";
  int parallel = 0;                                    // 0: cores / threads per trial
  int threads = 0;                                     // threads per trial (0: the base spec's, else 1)
  nlohmann::json launcher = nlohmann::json::object();  // {name: local|slurm, ...options}
  std::vector<SweepTrial> trials;                      // the expansion
  std::vector<std::string> swept_keys() const;         // dims' keys, plus "seed" when seeds are swept
};

// Reads a sweep spec (a YAML with `base:`), or an experiment spec to be swept from the command
// line, and applies the command-line arguments (swept or fixed overrides). Expands the trials.
// Throws il::Error with the file and key on malformed input.
SweepSpec load_sweep_spec(const fs::path& file, const std::vector<std::string>& args);
SweepSpec parse_sweep_spec(const std::string& yaml, const std::string& file_label, const fs::path& base_dir,
                           const std::vector<std::string>& args);
// Expands spec.dims/seeds into spec.trials (called by the loaders).
void expand_trials(SweepSpec& spec);
// Splits a command-line value at top-level commas ("1,[2,3],'a,b'" -> 3 values).
std::vector<std::string> split_sweep_values(const std::string& value);

struct SweepOptions {
  fs::path runner;                    // the runner executable the trials run with
  std::vector<fs::path> plugin_dirs;  // passed on as --plugin-path
  fs::path sweep_dir;                 // empty: derived from the spec
  std::string launcher;               // overrides spec.launcher.name
  int parallel = 0;                   // overrides spec.parallel
  bool dry_run = false;               // print what would run / the sbatch script
  bool wait = false;                  // slurm: wait for the array job (sbatch --wait)
  bool report = true;                 // write the sweep report at the end (local, or slurm --wait)
  bool quiet = false;
};

// A prepared sweep: the spec, its directory and the manifest on disk.
struct Sweep {
  SweepSpec spec;
  fs::path dir;
  std::string id;
  int trial_threads = 1;
  bool pass_threads = false;  // the base spec sets no threads: trials get threads=<trial_threads>
  std::vector<std::string> trial_command(const SweepTrial& t, const SweepOptions& opt) const;  // argv
};

// Validates every trial against the plugins (invalid trials are recorded failed, never launched),
// creates or reopens the sweep directory and merges the manifest (completed trials stay done).
Sweep prepare_sweep(const SweepSpec& spec, PluginRegistry& registry, const SweepOptions& opt);
// Reopens an existing sweep directory from its manifest (for --trial K, reports, resubmission).
Sweep open_sweep(const fs::path& sweep_dir);

// The manifest: sweep.json, read-modify-written under an flock so array tasks can update it.
nlohmann::json read_manifest(const fs::path& sweep_dir);
void update_manifest(const fs::path& sweep_dir, const std::function<void(nlohmann::json&)>& fn);
// "done" when the trial's run directory holds a finished run of every stage in its spec.yaml.
bool trial_run_complete(const fs::path& run_dir);
// A dotted path ("stages.eval_trained.mean_reward") into a summary.json; null if absent.
nlohmann::json objective_value(const nlohmann::json& summary, const std::string& path);

// Runs trial `index` of a prepared sweep in this process's child and records it in the manifest
// (what every array task does). Returns 0 when the trial is done.
int run_sweep_trial(const Sweep& sweep, int index, const SweepOptions& opt);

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

// Prepares the sweep and launches every trial that is not done. Returns the exit code
// (0: all trials done or submitted; 1: some failed; 130: interrupted).
int run_sweep(const SweepSpec& spec, PluginRegistry& registry, const SweepOptions& opt);

// The sweep report in <sweep_dir>/report/: report.md (trials sorted by the objective, per-setting
// means with 95 % Student-t CIs over seeds), trials.csv, settings.csv, report.json and, per swept
// parameter, objective_vs_<key>.{dat,gp,png,svg} (gnuplot; skipped with a note when it is absent).
void write_sweep_report(const fs::path& sweep_dir);

}  // namespace il
