// Sweep specs: the grammar (a sweep YAML with `base:`, or an experiment spec plus command-line
// values in Hydra's multirun style) and its expansion into trials. See docs/sweeps.md.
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
//   objective: stages.eval_trained.mean_reward    # a path into each trial's summary.json (no default)
//   direction: max                                # max | min
//   parallel: 2                                   # local launcher; default cores / trial threads
//   threads: 1                                    # threads per trial when the base spec sets none
//   launcher: {name: slurm, cpus: 2, mem: 4G, time: "01:00:00", partition: debug}
//
// Command line: `runner sweep configs/dagger.yaml train.iterations=5,10,20 seed=0,1,2
// objective=stages.eval_dagger.mean_reward`; values with top-level commas, choice(a,b),
// range(a,b[,step]) (stop excluded, as in Hydra), uniform(a,b), loguniform(a,b), randint(a,b) are
// swept, anything else is a fixed override.
#pragma once
#include <cstdint>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace il {

namespace fs = std::filesystem;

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
  // A dotted path into each trial's summary.json. Empty: none was given; the trials run and the
  // report says there is no best setting (a stage name is the study's, never the framework's).
  std::string objective;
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

}  // namespace il
