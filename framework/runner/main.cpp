// runner: runs experiments described by YAML specs, lists plugins, validates specs.
//   runner SPEC [KEY=VALUE ...]        run an experiment (same as `runner run`)
//   runner validate SPEC [KEY=VALUE ...]
//   runner plugins [NAME]
//   runner resume RUN_DIR [--from STAGE]
//   runner evaluate --policy CHECKPOINT|PLUGIN --env ENV --seeds A:B
#include <spdlog/spdlog.h>
#include <CLI/CLI.hpp>

#include <cstdio>
#include <iostream>
#include <set>

#include "cmd_evaluate.h"
#include "commands.h"
#include "il/error.h"
#include "il/files.h"
#include "il/registry.h"
#include "il/run.h"
#include "il/spec.h"

using namespace il;

namespace {

std::vector<fs::path> g_plugin_dirs;

PluginRegistry make_registry() { return PluginRegistry(PluginRegistry::default_search_path(g_plugin_dirs)); }

void add_common(CLI::App* app) { add_plugin_path_option(app, g_plugin_dirs); }

std::string value_str(const Value& v) {
  return std::visit(
      [](const auto& x) -> std::string {
        using T = std::decay_t<decltype(x)>;
        if constexpr (std::is_same_v<T, std::monostate>)
          return "(required)";
        else if constexpr (std::is_same_v<T, bool>)
          return x ? "true" : "false";
        else if constexpr (std::is_same_v<T, int64_t>)
          return std::to_string(x);
        else if constexpr (std::is_same_v<T, double>) {
          char b[64];
          std::snprintf(b, sizeof b, "%g", x);
          return b;
        } else if constexpr (std::is_same_v<T, std::string>)
          return "\"" + x + "\"";
        else if constexpr (std::is_same_v<T, std::shared_ptr<ComponentSpec>>)
          return "{plugin: " + x->plugin + "}";
        else {
          std::string s = "[";
          for (std::size_t i = 0; i < x.size(); ++i) {
            if (i) s += ", ";
            if constexpr (std::is_same_v<T, std::vector<std::string>>)
              s += x[i];
            else
              s += std::to_string(x[i]);
          }
          return s + "]";
        }
      },
      v);
}

int cmd_plugins(const std::string& name) {
  PluginRegistry reg = make_registry();
  if (!name.empty()) {
    const LoadedPlugin& p = reg.get(name);
    const auto* d = p.descriptor;
    std::cout << d->name << " (" << kind_name(d->kind) << ") — " << (d->summary ? d->summary : "") << "\n";
    std::cout << "  file: " << p.file.string() << "\n";
    auto outs = p.outputs();
    if (!outs.empty()) {
      std::cout << "  outputs:";
      for (const auto& o : outs) std::cout << " " << o;
      std::cout << "\n";
    }
    std::cout << "\nparameters:\n";
    if (p.schema.params().empty()) std::cout << "  (none)\n";
    for (const auto& pd : p.schema.params()) {
      std::string def = pd.required                                                ? "required"
                        : std::holds_alternative<std::monostate>(pd.default_value) ? "optional"
                        : pd.type == ParamType::Component
                            ? "default {plugin: " + std::get<std::string>(pd.default_value) + "}"
                            : "default " + value_str(pd.default_value);
      std::cout << "  " << pd.name << " (" << type_name(pd.type) << ", " << def << ")\n      " << pd.doc;
      ParamDef tmp = pd;
      std::string exp = tmp.expected();
      if (pd.min || pd.max || !pd.choices.empty()) std::cout << " [" << exp << "]";
      std::cout << "\n";
    }
    if (d->details) std::cout << "\n" << d->details << "\n";
    return 0;
  }
  std::vector<std::string> errors;
  auto all = reg.load_all(errors);
  for (auto kind : {PluginKind::Env, PluginKind::Policy, PluginKind::Algorithm, PluginKind::Evaluator}) {
    std::cout << kind_name(kind) << "s:\n";
    int n = 0;
    for (const auto* p : all) {
      if (p->kind() != kind) continue;
      ++n;
      std::printf("  %-22s %s\n", p->name().c_str(), p->descriptor->summary ? p->descriptor->summary : "");
      for (const auto& pd : p->schema.params()) {
        std::string def = pd.required                                                ? "required"
                          : std::holds_alternative<std::monostate>(pd.default_value) ? "optional"
                          : pd.type == ParamType::Component ? std::get<std::string>(pd.default_value)
                                                            : value_str(pd.default_value);
        std::printf("      %-24s %-14s %-12s %s\n", pd.name.c_str(), type_name(pd.type), def.c_str(), pd.doc.c_str());
      }
    }
    if (n == 0) std::cout << "  (none)\n";
  }
  std::cout << "search path:";
  for (const auto& d : reg.search_path()) std::cout << " " << d.string();
  std::cout << "\n";
  for (const auto& e : errors) std::cerr << "warning: " << e << "\n";
  return errors.empty() ? 0 : 1;
}

int report_spec_errors(const SpecErrors& e) {
  const auto& errs = e.errors();
  std::size_t shown = std::min<std::size_t>(errs.size(), 12);
  for (std::size_t i = 0; i < shown; ++i) std::cerr << errs[i].what() << "\n";
  if (errs.size() > shown) std::cerr << "... and " << errs.size() - shown << " more error(s)\n";
  std::cerr << errs.size() << " error(s); nothing was run.\n";
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  // `runner SPEC ...` is `runner run SPEC ...`.
  static const std::set<std::string> commands = {"run",   "validate", "plugins",  "resume", "evaluate",
                                                 "trace", "bench",    "report",   "sweep",  "export-dataset",
                                                 "-h",    "--help",   "--version"};
  std::vector<std::string> args(argv + 1, argv + argc);
  // Shared options may precede the command (`runner --plugin-path DIR validate SPEC`): they move
  // behind it, where every command declares them, so they never change which command runs.
  std::vector<std::string> leading;
  while (!args.empty()) {
    if (args[0] == "--plugin-path" && args.size() >= 2) {
      leading.insert(leading.end(), args.begin(), args.begin() + 2);
      args.erase(args.begin(), args.begin() + 2);
    } else if (args[0].rfind("--plugin-path=", 0) == 0) {
      leading.push_back(args[0]);
      args.erase(args.begin());
    } else {
      break;
    }
  }
  if (!args.empty() && !commands.count(args[0])) args.insert(args.begin(), "run");
  if (!args.empty()) args.insert(args.begin() + 1, leading.begin(), leading.end());

  CLI::App app{
      "runner: imitation-learning experiments from YAML specs (plugins: environments, policies, algorithms, "
      "evaluators)"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "runner 0.1.0 (plugin ABI " + std::to_string(IL_PLUGIN_ABI_VERSION) + ")");

  std::string spec_file, run_dir, from_stage, plugin_name;
  std::vector<std::string> overrides;
  bool print_spec = false;

  auto* run = app.add_subcommand("run", "Run an experiment: runner [run] SPEC [KEY=VALUE ...]");
  run->add_option("spec", spec_file, "Experiment spec (YAML)")->required();
  run->add_option("overrides", overrides,
                  "Overrides KEY=VALUE with the spec's dotted keys (bc.epochs=5 seed=3); ~KEY deletes");
  run->add_option("--run-dir", run_dir, "Write the run here instead of results/<experiment>/<run-id>");
  add_common(run);

  auto* validate = app.add_subcommand("validate", "Check a spec against the plugins' schemas without running it");
  validate->add_option("spec", spec_file, "Experiment spec (YAML)")->required();
  validate->add_option("overrides", overrides, "Overrides KEY=VALUE");
  validate->add_flag("--print", print_spec, "Print the fully resolved spec");
  add_common(validate);

  auto* plugins = app.add_subcommand("plugins", "List plugins and their parameters, or describe one");
  plugins->add_option("name", plugin_name, "A plugin to describe in full");
  add_common(plugins);

  auto* resume = app.add_subcommand("resume", "Continue an interrupted or failed run: completed stages are skipped");
  resume->add_option("run_dir", run_dir, "The run directory (results/<experiment>/<run-id>)")->required();
  resume->add_option("--from", from_stage, "Re-run this stage and all later ones");
  std::string only_stage;
  resume->add_option("--only", only_stage, "Re-run just this stage (its inputs come from the run's earlier stages)");
  add_common(resume);

  EvaluateArgs eval_args;
  auto* evaluate = add_evaluate_command(app, eval_args);
  add_common(evaluate);
  register_tool_commands(app, g_plugin_dirs);

  try {
    std::vector<const char*> cargv = {argv[0]};
    for (auto& a : args) cargv.push_back(a.c_str());
    app.parse(static_cast<int>(cargv.size()), const_cast<char**>(cargv.data()));
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }

  try {
    if (*plugins) return cmd_plugins(plugin_name);
    if (*validate) {
      PluginRegistry reg = make_registry();
      auto spec = load_spec(spec_file, overrides, reg);
      if (print_spec) std::cout << spec.resolved_yaml;
      std::cerr << spec_file << ": OK (" << spec.stages.size() << " stage(s))\n";
      return 0;
    }
    if (*run) {
      PluginRegistry reg = make_registry();
      auto spec = load_spec(spec_file, overrides, reg);
      RunOptions opt;
      opt.run_dir = run_dir;
      auto dir = run_experiment(spec, reg, opt);
      std::cout << dir.string() << "\n";
      return 0;
    }
    if (*resume) {
      PluginRegistry reg = make_registry();
      fs::path d = run_dir;
      if (!entry_exists(d / "spec.yaml")) throw Error(d.string() + ": not a run directory (no spec.yaml)");
      // state.json is read by run_experiment; a FIFO, a device or a loop there is named here.
      if (entry_exists(d / "state.json")) check_input_file(d / "state.json");
      auto spec = load_spec(d / "spec.yaml", {}, reg);
      RunOptions opt;
      opt.run_dir = d;
      opt.resume = true;
      opt.from_stage = from_stage;
      opt.only_stage = only_stage;
      if (!from_stage.empty() && !spec.stage(from_stage))
        throw Error("--from: no stage '" + from_stage + "' in this run");
      if (!only_stage.empty() && !spec.stage(only_stage))
        throw Error("--only: no stage '" + only_stage + "' in this run");
      run_experiment(spec, reg, opt);
      std::cout << d.string() << "\n";
      return 0;
    }
    if (*evaluate) {
      PluginRegistry reg = make_registry();
      return run_evaluate(eval_args, reg);
    }
    return run_tool_command(app);
  } catch (const SpecErrors& e) {
    return report_spec_errors(e);
  } catch (const std::exception& e) {
    std::cerr << "error: " << il::error_message(e) << "\n";
    return 1;
  }
}
