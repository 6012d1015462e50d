// Experiment specs (YAML). An experiment names its environment and its stages; each stage is a
// top-level section naming an algorithm or evaluator plugin with its parameters:
//
//   experiment: point_mass
//   seed: 0
//   env: {plugin: point_mass, max_steps: 200}
//   stages: [train, evaluate]
//   train:    {plugin: cem, iterations: 20}
//   evaluate: {plugin: evaluator, checkpoint: "@train/policy", seeds: "1000:1050"}
//
// A stage section may also say `cache: true` (see StageSpec::cache).
// Everything is validated against the plugins' schemas before anything runs; every error names
// the file, line and column, the key path and what was expected. Overrides use the same dotted
// keys as the file (Hydra style): `train.iterations=5 seed=3`, `~key` deletes a key.
// A mapping may say `include: FILE` or `include: [FILE, ...]`: those files (relative to the
// including file's folder) are merged in order, then the mapping's own keys on top; mappings
// merge key by key, anything else replaces, `key: null` removes an included key; command-line
// overrides apply last (docs/specs.md).
#pragma once
#include <filesystem>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "il/error.h"
#include "il/params.h"

namespace il {

namespace fs = std::filesystem;
class PluginRegistry;

struct Override {
  std::vector<std::string> path;  // "bc.epochs" -> {"bc", "epochs"}
  std::string value;              // YAML text of the new value
  bool remove = false;            // "~bc.epochs"
  std::string text;               // as typed
};
// Parses "a.b=value" / "~a.b"; throws il::Error on malformed input (control characters such as
// a newline are refused: they could smuggle extra YAML into the spec).
Override parse_override(const std::string& arg);

// Names that become directory names or reach scripts (experiment and stage names): 1-100 of
// [A-Za-z0-9_.-], not starting with '.' or '-'.
bool is_plain_name(const std::string& name);

struct StageSpec {
  std::string name;
  ComponentSpec component;  // kind Algorithm or Evaluator
  std::vector<std::string> outputs;
  // `cache: true` in the stage's section: reuse the outputs of an identical earlier run of this
  // stage (same plugin, parameters and seed) from <results_dir>/.cache instead of recomputing
  // them (e.g. a trained expert). Only for stages without '@' artifact inputs.
  bool cache = false;
};

struct ExperimentSpec {
  std::string file;                   // the spec file as given
  std::vector<std::string> includes;  // the files its `include:` entries read, in reading order
  std::string experiment;
  std::string description;
  int64_t seed = 0;
  int64_t threads = 0;  // 0: the machine's cores
  std::string results_dir = "results";
  std::vector<std::string> logging;    // metric sinks (`logging:`): jsonl and optionally csv, tensorboard
  std::shared_ptr<ComponentSpec> env;  // may be null when no stage needs one
  std::vector<StageSpec> stages;
  // `compare: {role: stage, ...}`: the roles of the stages a report compares (e.g. expert, bc,
  // dagger), in the order written. Reports read it from the run's spec.yaml and guess no role
  // from names; an evaluation without a role is shown under its stage name.
  std::vector<std::pair<std::string, std::string>> compare;
  // `report_sections: [{plugin: NAME, ...}, ...]`: report plugins (kind Report) that add their
  // sections and figures to the run's report (framework/report, docs/report.md).
  std::vector<ComponentSpec> report_sections;
  std::vector<std::string> overrides;  // as given on the command line
  std::string resolved_yaml;           // the fully resolved spec, defaults filled in
  const StageSpec* stage(const std::string& name) const;
};

ExperimentSpec load_spec(const fs::path& file, const std::vector<std::string>& overrides, PluginRegistry& registry);
// Same, from text (file_label is used in messages).
ExperimentSpec parse_spec(const std::string& yaml, const std::string& file_label,
                          const std::vector<std::string>& overrides, PluginRegistry& registry);

// A component written as YAML, checked against its plugin's schema (PluginRegistry::parse_component;
// component_to_yaml in il/params.h writes it).
ComponentSpec component_from_yaml(const std::string& yaml, PluginKind kind, const std::string& file_label,
                                  PluginRegistry& registry);

}  // namespace il
