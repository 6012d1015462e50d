// A prepared sweep: its spec, its directory and manifest, the trial command lines; running one
// trial (what every array task does) and running the whole sweep through a launcher.
// Sweep directory: <results_dir>/<experiment>/sweep-<name>-<hash>/ (the hash covers the base spec
// text and the trial list, so re-running the same sweep resumes it) holding sweep.json,
// trial_<K>/ (a normal run directory, plus runner.out with the trial process's output), report/
// and, for Slurm, sweep.sbatch and slurm/.
#pragma once
#include <filesystem>
#include <string>
#include <vector>

#include "il/sweep/manifest.h"
#include "il/sweep/spec.h"

namespace il {

namespace fs = std::filesystem;
class PluginRegistry;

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

struct Sweep {
  SweepSpec spec;
  fs::path dir;
  std::string id;
  int trial_threads = 1;
  bool pass_threads = false;  // the base spec sets no threads: trials get threads=<trial_threads>
  std::vector<std::string> trial_command(const SweepTrial& t, const SweepOptions& opt) const;  // argv
};

// Validates the objective against the base spec's stages and every trial against the plugins
// (invalid trials are recorded failed, never launched), creates or reopens the sweep directory
// and merges the manifest (completed trials stay done).
Sweep prepare_sweep(const SweepSpec& spec, PluginRegistry& registry, const SweepOptions& opt);
// Reopens an existing sweep directory from its manifest (for --trial K, reports, resubmission).
Sweep open_sweep(const fs::path& sweep_dir);

// Runs trial `index` of a prepared sweep in this process's child and records it in the manifest
// (what every array task does). Returns 0 when the trial is done.
int run_sweep_trial(const Sweep& sweep, int index, const SweepOptions& opt);

// Prepares the sweep and launches every trial that is not done. Returns the exit code
// (0: all trials done or submitted; 1: some failed; 130: interrupted).
int run_sweep(const SweepSpec& spec, PluginRegistry& registry, const SweepOptions& opt);

// The sweep report in <sweep_dir>/report/: report.md (trials sorted by the objective, per-setting
// means with 95 % Student-t CIs over seeds), trials.csv, settings.csv, report.json and, per swept
// parameter, objective_vs_<key>.{dat,gp,png,svg} (gnuplot; skipped with a note when it is absent).
// With a registry, every setting with two or more finished trials also gets the aggregate run
// report over its trials (il::write_multi_report: each evaluation's mean and 95 % CI across seeds,
// the comparisons paired by seed, the curves with bands, and the sections of the report plugins the
// base spec names) in report/seeds/ (only seeds swept) or report/setting_<K>/, linked from report.md.
void write_sweep_report(const fs::path& sweep_dir, PluginRegistry* registry = nullptr);

}  // namespace il
