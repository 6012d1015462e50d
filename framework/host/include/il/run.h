// Running an experiment: the run directory results/<experiment>/<run-id>/ holds spec.yaml (the
// resolved spec), log.txt, metrics.jsonl, summary.json, state.json (stage status and artifacts,
// for resume) and one folder per stage with its artifacts.
#pragma once
#include <filesystem>
#include <string>
#include <vector>

#include "il/spec.h"

namespace il {

class PluginRegistry;

struct RunOptions {
  std::filesystem::path run_dir;  // empty: results_dir/experiment/<UTC time>-seed<S>[-K], claimed exclusively
  std::string from_stage;         // re-run this stage and everything after it
  std::string only_stage;         // re-run just this stage (earlier stages' artifacts must exist)
  bool resume = false;            // continue a run directory: skip completed stages
};

// Returns the run directory. Throws il::Error when a stage fails (after recording it).
std::filesystem::path run_experiment(const ExperimentSpec& spec, PluginRegistry& registry, const RunOptions& options);

}  // namespace il
