#include "commands.h"

#include "il/registry.h"

il::PluginRegistry RunnerContext::registry() const {
  return il::PluginRegistry(il::PluginRegistry::default_search_path(plugin_dirs));
}

const std::vector<Command>& command_table() {
  static const std::vector<Command> table = {
      {"run", "Run an experiment: runner [run] SPEC [KEY=VALUE ...]", setup_run, run_run},
      {"validate", "Check a spec against the plugins' schemas without running it", setup_validate, run_validate},
      {"plugins", "List plugins and their parameters, or describe one", setup_plugins, run_plugins},
      {"resume", "Continue an interrupted or failed run: completed stages are skipped", setup_resume, run_resume},
      {"evaluate", "Evaluate a policy: one deterministic episode per seed, JSON on stdout", setup_evaluate,
       run_evaluate},
      {"trace",
       "Run one episode under an action schedule and write track.json, trajectory.json and frames (the layout of "
       "the CarRacing reference recordings)",
       setup_trace, run_trace},
      {"bench",
       "Measure an environment's steps/s and resets/s through the vector env (one JSON line per configuration)",
       setup_bench, run_bench},
      {"report", "Result report of runs (plots, tables, video): runner report RUN_DIR... ", setup_report, run_report},
      {"sweep",
       "Hyperparameter/seed sweeps: every trial a separate run under one sweep directory (local processes or a "
       "Slurm array job); re-running resumes",
       setup_sweep, run_sweep},
      {"export-dataset", "Convert a dataset to Minari's layout: runner export-dataset SRC --id NS/NAME-vN --out DIR",
       setup_export_dataset, run_export_dataset},
  };
  return table;
}

void add_shared_options(CLI::App& app, RunnerContext& context) {
  // One existing directory per occurrence: the arguments after it are never taken as more
  // directories, and a missing one is an error naming it.
  app.add_option("--plugin-path", context.plugin_dirs,
                 "Extra directory to search for plugins (one per --plugin-path, repeatable; also $IL_PLUGIN_PATH)")
      ->allow_extra_args(false)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll)
      ->check(CLI::ExistingDirectory);
}
