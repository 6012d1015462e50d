// Tool commands of the runner beyond running specs (evaluate, trace, bench): each in its own file.
#pragma once
#include <CLI/CLI.hpp>
#include <filesystem>
#include <vector>

void register_tool_commands(CLI::App& app, std::vector<std::filesystem::path>& plugin_dirs);
// Runs whichever tool command was parsed; returns the exit code.
int run_tool_command(CLI::App& app);
