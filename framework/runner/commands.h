// The runner's command table: every subcommand is one entry (name, help, setup, run), and the
// options that every command shares (--plugin-path) are declared once, on the runner itself, so
// they take one value each and may stand before or after the command's name.
#pragma once
#include <CLI/CLI.hpp>
#include <filesystem>
#include <vector>

namespace il {
class PluginRegistry;
}

// The values of the shared options, handed to every command's run.
struct RunnerContext {
  std::vector<std::filesystem::path> plugin_dirs;  // --plugin-path DIR (repeatable), searched first
  il::PluginRegistry registry() const;             // the plugins: plugin_dirs, $IL_PLUGIN_PATH, defaults
};

struct Command {
  const char* name;
  const char* help;
  void (*setup)(CLI::App& command);          // declares the command's own arguments and options
  int (*run)(const RunnerContext& context);  // runs it after parsing; returns the exit code
};

// Every subcommand, in `runner --help` order; the first ("run") is the one `runner SPEC ...` means.
const std::vector<Command>& command_table();
// Declares the shared options on the runner's top-level app.
void add_shared_options(CLI::App& app, RunnerContext& context);

// The commands' setup/run functions, each pair in its own cmd_*.cpp.
#define IL_RUNNER_COMMAND(id)         \
  void setup_##id(CLI::App& command); \
  int run_##id(const RunnerContext& context);
IL_RUNNER_COMMAND(run)
IL_RUNNER_COMMAND(validate)
IL_RUNNER_COMMAND(plugins)
IL_RUNNER_COMMAND(resume)
IL_RUNNER_COMMAND(evaluate)
IL_RUNNER_COMMAND(trace)
IL_RUNNER_COMMAND(bench)
IL_RUNNER_COMMAND(report)
IL_RUNNER_COMMAND(sweep)
IL_RUNNER_COMMAND(export_dataset)
#undef IL_RUNNER_COMMAND
