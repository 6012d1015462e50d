// runner [run] SPEC [KEY=VALUE ...], runner validate SPEC [KEY=VALUE ...] [--print], runner resume
// RUN_DIR [--from STAGE | --only STAGE]: experiments from specs.
#include <iostream>

#include "commands.h"
#include "il/error.h"
#include "il/files.h"
#include "il/registry.h"
#include "il/run.h"
#include "il/spec.h"

using namespace il;

namespace {

struct SpecArgs {
  std::string spec;
  std::vector<std::string> overrides;
  std::string run_dir;
  bool print = false;
} g_spec;

struct ResumeArgs {
  std::string run_dir, from, only;
} g_resume;

void add_spec_arguments(CLI::App& cmd, const char* overrides_help) {
  cmd.add_option("spec", g_spec.spec, "Experiment spec (YAML)")->required();
  cmd.add_option("overrides", g_spec.overrides, overrides_help);
}

}  // namespace

void setup_run(CLI::App& cmd) {
  add_spec_arguments(cmd, "Overrides KEY=VALUE with the spec's dotted keys (bc.epochs=5 seed=3); ~KEY deletes");
  cmd.add_option("--run-dir", g_spec.run_dir, "Write the run here instead of results/<experiment>/<run-id>");
}

int run_run(const RunnerContext& context) {
  PluginRegistry reg = context.registry();
  auto spec = load_spec(g_spec.spec, g_spec.overrides, reg);
  RunOptions opt;
  opt.run_dir = g_spec.run_dir;
  auto dir = run_experiment(spec, reg, opt);
  std::cout << dir.string() << "\n";
  return 0;
}

void setup_validate(CLI::App& cmd) {
  add_spec_arguments(cmd, "Overrides KEY=VALUE");
  cmd.add_flag("--print", g_spec.print, "Print the fully resolved spec");
}

int run_validate(const RunnerContext& context) {
  PluginRegistry reg = context.registry();
  auto spec = load_spec(g_spec.spec, g_spec.overrides, reg);
  if (g_spec.print) std::cout << spec.resolved_yaml;
  std::cerr << g_spec.spec << ": OK (" << spec.stages.size() << " stage(s))\n";
  return 0;
}

void setup_resume(CLI::App& cmd) {
  cmd.add_option("run_dir", g_resume.run_dir, "The run directory (results/<experiment>/<run-id>)")->required();
  cmd.add_option("--from", g_resume.from, "Re-run this stage and all later ones");
  cmd.add_option("--only", g_resume.only, "Re-run just this stage (its inputs come from the run's earlier stages)");
}

int run_resume(const RunnerContext& context) {
  PluginRegistry reg = context.registry();
  fs::path d = g_resume.run_dir;
  if (!entry_exists(d / "spec.yaml")) throw Error(d.string() + ": not a run directory (no spec.yaml)");
  // state.json is read by run_experiment; a FIFO, a device or a loop there is named here.
  if (entry_exists(d / "state.json")) check_input_file(d / "state.json");
  auto spec = load_spec(d / "spec.yaml", {}, reg);
  RunOptions opt;
  opt.run_dir = d;
  opt.resume = true;
  opt.from_stage = g_resume.from;
  opt.only_stage = g_resume.only;
  if (!opt.from_stage.empty() && !spec.stage(opt.from_stage))
    throw Error("--from: no stage '" + opt.from_stage + "' in this run");
  if (!opt.only_stage.empty() && !spec.stage(opt.only_stage))
    throw Error("--only: no stage '" + opt.only_stage + "' in this run");
  run_experiment(spec, reg, opt);
  std::cout << d.string() << "\n";
  return 0;
}
