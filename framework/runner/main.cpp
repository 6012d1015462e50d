// runner: runs experiments described by YAML specs, lists plugins, validates specs, and the tools
// (evaluate, trace, bench, report, sweep, export-dataset). Each subcommand is one entry of
// command_table() (commands.cpp); the shared options (--plugin-path) are declared once, here.
//   runner [--plugin-path DIR]... [COMMAND] ARGS...   COMMAND defaults to run: runner SPEC [KEY=VALUE ...]
#include <CLI/CLI.hpp>
#include <iostream>
#include <string>

#include "blas_kernels.h"
#include "commands.h"
#include "il/error.h"
#include "il/plugin.h"
#include "il/spec.h"

using namespace il;

namespace {

int report_spec_errors(const SpecErrors& e) {
  const auto& errs = e.errors();
  std::size_t shown = std::min<std::size_t>(errs.size(), 12);
  for (std::size_t i = 0; i < shown; ++i) std::cerr << errs[i].what() << "\n";
  if (errs.size() > shown) std::cerr << "... and " << errs.size() - shown << " more error(s)\n";
  std::cerr << errs.size() << " error(s); nothing was run.\n";
  return 2;
}

bool is_command(const std::string& word) {
  for (const auto& c : command_table())
    if (word == c.name) return true;
  return false;
}

// `runner SPEC ...` is `runner run SPEC ...`: the first word that is neither a shared option (with
// its value) nor an option names the command, else "run" goes in front of it.
void insert_default_command(std::vector<std::string>& args) {
  std::size_t i = 0;
  while (i < args.size()) {
    if (args[i] == "--plugin-path")
      i += 2;
    else if (args[i].rfind("--plugin-path=", 0) == 0)
      ++i;
    else
      break;
  }
  if (i < args.size() && !args[i].empty() && args[i][0] != '-' && !is_command(args[i]))
    args.insert(args.begin() + static_cast<std::ptrdiff_t>(i), command_table().front().name);
}

}  // namespace

int main(int argc, char** argv) {
  il::pin_blas_kernels(argv);  // before anything: it may re-execute the runner
  std::vector<std::string> args(argv + 1, argv + argc);
  insert_default_command(args);

  CLI::App app{
      "runner: imitation-learning experiments from YAML specs (plugins: environments, policies, algorithms, "
      "evaluators)"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "runner 0.1.0 (plugin ABI " + std::to_string(IL_PLUGIN_ABI_VERSION) + ")");
  RunnerContext context;
  add_shared_options(app, context);
  std::vector<std::pair<const Command*, CLI::App*>> parsed;
  for (const auto& c : command_table()) {
    CLI::App* sub = app.add_subcommand(c.name, c.help);
    sub->fallthrough();  // the shared options after the command's name too
    c.setup(*sub);
    parsed.emplace_back(&c, sub);
  }

  try {
    std::vector<const char*> cargv = {argv[0]};
    for (auto& a : args) cargv.push_back(a.c_str());
    app.parse(static_cast<int>(cargv.size()), const_cast<char**>(cargv.data()));
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }

  try {
    for (const auto& [command, sub] : parsed)
      if (*sub) return command->run(context);
    throw Error("no command given; see runner --help");
  } catch (const SpecErrors& e) {
    return report_spec_errors(e);
  } catch (const std::exception& e) {
    std::cerr << "error: " << il::error_message(e) << "\n";
    return 1;
  }
}
