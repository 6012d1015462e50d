// runner sweep SPEC [KEY=V1,V2 ...]: hyperparameter sweeps (il_sweep, framework/sweep; docs/sweeps.md).
//   runner sweep experiments/point_mass_sweep.yaml            run every trial not yet done (local)
//   runner sweep configs/dagger.yaml train.iterations=5,10,20 seed=0,1,2
//   runner sweep SPEC --launcher slurm [--dry-run] [--wait]   sbatch array job (--dry-run prints it)
//   runner sweep SPEC|SWEEP_DIR --trial K                     run one trial (array tasks, k8s, parallel)
//   runner sweep SPEC|SWEEP_DIR --list                        trials and their status
//   runner sweep SWEEP_DIR                                    resume the sweep stored in SWEEP_DIR
#include <CLI/CLI.hpp>
#include <cstdio>
#include <iostream>

#include "commands.h"
#include "il/error.h"
#include "il/registry.h"
#include "il/sweep.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

struct SweepArgs {
  std::string spec, launcher, sweep_dir;
  std::vector<std::string> args;
  int parallel = 0, trial = -1;
  bool dry_run = false, wait = false, no_report = false, list = false, report_only = false;
} g_opt;

il::SweepOptions options(const RunnerContext& ctx) {
  il::SweepOptions o;
  std::error_code ec;
  o.runner = fs::read_symlink("/proc/self/exe", ec);
  if (ec) throw il::Error("cannot find the runner executable (/proc/self/exe)");
  o.plugin_dirs = ctx.plugin_dirs;
  o.sweep_dir = g_opt.sweep_dir;
  o.launcher = g_opt.launcher;
  o.parallel = g_opt.parallel;
  o.dry_run = g_opt.dry_run;
  o.wait = g_opt.wait;
  o.report = !g_opt.no_report;
  return o;
}

void print_list(const fs::path& dir) {
  json m = il::read_manifest(dir);
  std::printf("%s (%zu trial(s))\n", dir.c_str(), m["trials"].size());
  for (const auto& t : m["trials"]) {
    std::string ov;
    for (const auto& o : t["overrides"]) ov += (ov.empty() ? "" : " ") + o.get<std::string>();
    std::string obj = t["objective"].is_number() ? t["objective"].dump() : "";
    std::printf("  %4d  %-8s %-12s %s\n", t.value("index", 0), t.value("status", std::string()).c_str(), obj.c_str(),
                ov.c_str());
  }
}

}  // namespace

void setup_sweep(CLI::App& cmd) {
  auto* c = &cmd;
  c->add_option("spec", g_opt.spec,
                "Sweep spec (experiments/*.yaml), an experiment spec to sweep, or a sweep directory")
      ->required();
  c->add_option("args", g_opt.args,
                "KEY=V1,V2,... (swept; also choice(), range(a,b[,step]), uniform(), loguniform(), randint()) "
                "or KEY=VALUE (fixed), seed=0,1,2, mode=random, objective=stages.STAGE.KEY, direction=max|min");
  c->add_option("--launcher", g_opt.launcher, "local (default) or slurm (default: the spec's launcher.name)");
  c->add_option("--parallel", g_opt.parallel, "Trials at a time (local; slurm: array throttle %N)")
      ->check(CLI::PositiveNumber);
  c->add_option("--sweep-dir", g_opt.sweep_dir, "Sweep directory (default results/<experiment>/sweep-<name>-<hash>)");
  c->add_option("--trial", g_opt.trial, "Run only trial K (what each Slurm array task does)")
      ->check(CLI::NonNegativeNumber);
  c->add_flag("--dry-run", g_opt.dry_run, "Print the trial commands (local) or the sbatch script (slurm); run nothing");
  c->add_flag("--wait", g_opt.wait, "slurm: wait for the array job to end (sbatch --wait), then write the report");
  c->add_flag("--no-report", g_opt.no_report, "Do not write the sweep report at the end");
  c->add_flag("--list", g_opt.list, "List the trials with their status and objective");
  c->add_flag("--report", g_opt.report_only, "Only (re)write the sweep report of SWEEP_DIR");
}

int run_sweep(const RunnerContext& context) {
  il::SweepOptions opt = options(context);
  fs::path spec_path = g_opt.spec;
  bool is_dir = fs::is_directory(spec_path);
  if (is_dir) {
    if (!g_opt.args.empty()) throw il::Error("a sweep directory takes no overrides (it resumes the stored sweep)");
    if (g_opt.report_only) {
      il::PluginRegistry reg(il::PluginRegistry::default_search_path(opt.plugin_dirs));
      il::write_sweep_report(spec_path, &reg);
      std::cout << (spec_path / "report" / "report.md").string() << "\n";
      return 0;
    }
    if (g_opt.list) {
      print_list(spec_path);
      return 0;
    }
    il::Sweep sw = il::open_sweep(spec_path);
    if (g_opt.trial >= 0) return il::run_sweep_trial(sw, g_opt.trial, opt);
    opt.sweep_dir = sw.dir;
    il::PluginRegistry reg(il::PluginRegistry::default_search_path(opt.plugin_dirs));
    return il::run_sweep(sw.spec, reg, opt);
  }
  il::SweepSpec spec = il::load_sweep_spec(spec_path, g_opt.args);
  il::PluginRegistry reg(il::PluginRegistry::default_search_path(opt.plugin_dirs));
  if (g_opt.trial >= 0 || g_opt.list || g_opt.report_only) {
    il::SweepOptions prep = opt;
    prep.dry_run = false;
    il::Sweep sw = il::prepare_sweep(spec, reg, prep);
    if (g_opt.list) {
      print_list(sw.dir);
      return 0;
    }
    if (g_opt.report_only) {
      il::write_sweep_report(sw.dir, &reg);
      std::cout << (sw.dir / "report" / "report.md").string() << "\n";
      return 0;
    }
    return il::run_sweep_trial(sw, g_opt.trial, opt);
  }
  return il::run_sweep(spec, reg, opt);
}
