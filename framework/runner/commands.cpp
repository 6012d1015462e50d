#include "commands.h"

#include "il/error.h"

// Each tool command lives in its own file (cmd_*.cpp) and is only registered and dispatched here.
CLI::App* add_trace_command(CLI::App& app, std::vector<std::filesystem::path>& plugin_dirs);
int run_trace_command();
CLI::App* add_bench_command(CLI::App& app, std::vector<std::filesystem::path>& plugin_dirs);
int run_bench_command();
CLI::App* add_sweep_command(CLI::App& app, std::vector<std::filesystem::path>& plugin_dirs);
int run_sweep_command();
CLI::App* add_report_command(CLI::App& app, std::vector<std::filesystem::path>& plugin_dirs);
int run_report_command();
CLI::App* add_export_command(CLI::App& app);
int run_export_command();

namespace {
CLI::App* g_trace = nullptr;
CLI::App* g_bench = nullptr;
CLI::App* g_sweep = nullptr;
CLI::App* g_report = nullptr;
CLI::App* g_export = nullptr;
}  // namespace

// evaluate is registered and dispatched in main.cpp (add_evaluate_command), not here.
void register_tool_commands(CLI::App& app, std::vector<std::filesystem::path>& plugin_dirs) {
  g_trace = add_trace_command(app, plugin_dirs);
  g_bench = add_bench_command(app, plugin_dirs);
  g_sweep = add_sweep_command(app, plugin_dirs);
  g_report = add_report_command(app, plugin_dirs);
  g_export = add_export_command(app);
}

int run_tool_command(CLI::App& app) {
  (void)app;
  if (g_trace && *g_trace) return run_trace_command();
  if (g_bench && *g_bench) return run_bench_command();
  if (g_sweep && *g_sweep) return run_sweep_command();
  if (g_report && *g_report) return run_report_command();
  if (g_export && *g_export) return run_export_command();
  throw il::Error("no command given; see runner --help");
}

CLI::Option* add_plugin_path_option(CLI::App* command, std::vector<std::filesystem::path>& plugin_dirs) {
  return command
      ->add_option("--plugin-path", plugin_dirs,
                   "Extra directory to search for plugins (one per --plugin-path, repeatable; also $IL_PLUGIN_PATH)")
      ->allow_extra_args(false)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll)
      ->check(CLI::ExistingDirectory);
}
