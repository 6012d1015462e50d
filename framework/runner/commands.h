// Tool commands of the runner beyond running specs (evaluate, trace, bench): each in its own file.
#pragma once
#include <CLI/CLI.hpp>
#include <filesystem>
#include <vector>

// The one --plugin-path option every command shares: one existing directory per occurrence
// (repeatable), so the arguments after it are never taken as more directories.
CLI::Option* add_plugin_path_option(CLI::App* command, std::vector<std::filesystem::path>& plugin_dirs);

void register_tool_commands(CLI::App& app, std::vector<std::filesystem::path>& plugin_dirs);
// Runs whichever tool command was parsed; returns the exit code.
int run_tool_command(CLI::App& app);
