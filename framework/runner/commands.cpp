#include "commands.h"

#include "il/error.h"

// evaluate / trace / bench are added by later work; for now they exist so `--help` lists them.
void register_tool_commands(CLI::App& app, std::vector<std::filesystem::path>& plugin_dirs) {
  (void)app;
  (void)plugin_dirs;
}

int run_tool_command(CLI::App& app) {
  (void)app;
  throw il::Error("no command given; see runner --help");
}
