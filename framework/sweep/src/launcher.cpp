// The launchers' registry by name, and the sweep: prepare, skip what is done, launch the rest, report.
#include <iostream>
#include <map>
#include <mutex>
#include <optional>

#include "file_lock.h"
#include "il/error.h"
#include "il/files.h"
#include "il/sweep/launcher.h"
#include "il/sweep/manifest.h"
#include "launchers.h"

namespace il {

using nlohmann::json;

namespace {

std::map<std::string, LauncherFactory>& launcher_table() {
  static std::map<std::string, LauncherFactory> t;
  return t;
}
std::mutex g_launcher_mu;

void register_builtin_launchers() {
  static std::once_flag once;
  std::call_once(once, [] {
    launcher_table().emplace("local", sweep_detail::make_local_launcher);
    launcher_table().emplace("slurm", sweep_detail::make_slurm_launcher);
  });
}

}  // namespace

void register_launcher(const std::string& name, LauncherFactory factory) {
  std::lock_guard lk(g_launcher_mu);
  launcher_table()[name] = std::move(factory);
}

std::vector<std::string> launcher_names() {
  register_builtin_launchers();
  std::lock_guard lk(g_launcher_mu);
  std::vector<std::string> n;
  for (const auto& [k, _] : launcher_table()) n.push_back(k);
  return n;
}

std::unique_ptr<Launcher> make_launcher(const std::string& name) {
  register_builtin_launchers();
  std::lock_guard lk(g_launcher_mu);
  auto it = launcher_table().find(name);
  if (it == launcher_table().end()) {
    std::string known;
    for (const auto& [k, _] : launcher_table()) known += (known.empty() ? "" : ", ") + k;
    throw Error("unknown launcher '" + name + "' (known: " + known + ")");
  }
  return it->second();
}

// --- the sweep ------------------------------------------------------------------------------------

int run_sweep(const SweepSpec& spec, PluginRegistry& registry, const SweepOptions& opt) {
  std::string lname = !opt.launcher.empty() ? opt.launcher : spec.launcher.value("name", std::string("local"));
  auto launcher = make_launcher(lname);
  Sweep sw = prepare_sweep(spec, registry, opt);
  std::vector<int> todo;
  int skipped = 0, invalid = 0;
  json m = fs::exists(sw.dir / "sweep.json") ? read_manifest(sw.dir) : json::object();
  for (const auto& t : sw.spec.trials) {
    std::string status = "pending";
    if (m.contains("trials"))
      if (json* r = find_trial(m, t.index)) status = r->value("status", "pending");
    if (status == "invalid") {
      ++invalid;
      if (!opt.quiet && !opt.dry_run)
        std::cerr << "trial " << t.index << ": " << (*find_trial(m, t.index))["error"].get<std::string>() << "\n";
      continue;
    }
    if (trial_run_complete(sw.dir / ("trial_" + std::to_string(t.index)))) {
      ++skipped;
      if (status != "done" && !opt.dry_run)
        update_manifest(sw.dir, [&](json& mm) {
          if (json* r = find_trial(mm, t.index)) {
            (*r)["status"] = "done";
            (*r)["error"] = nullptr;
            json summary = json::parse(read_file(sw.dir / ("trial_" + std::to_string(t.index)) / "summary.json"));
            json o = objective_value(summary, sw.spec.objective);
            (*r)["objective"] = o.is_number() ? o : json(nullptr);
          }
        });
      continue;
    }
    todo.push_back(t.index);
  }
  if (!opt.quiet && !opt.dry_run)
    std::cerr << "sweep " << sw.id << ": " << sw.spec.trials.size() << " trial(s): " << skipped << " already done, "
              << invalid << " invalid, " << todo.size() << " to run (" << lname << " launcher)\n";
  if (!opt.quiet && sw.spec.objective.empty())
    std::cerr
        << "sweep " << sw.id << ": no objective given, so there is no best setting (the trials run; "
        << "name one with objective: stages.<stage>.<key> in a sweep spec or objective=... on the command line)\n";
  std::optional<sweep_detail::FileLock> lock;
  if (!opt.dry_run && lname == "local") {
    lock.emplace(sw.dir / ".sweep.lock", true);
    if (!lock->held()) throw Error(sw.dir.string() + ": another `runner sweep` is running this sweep");
  }
  int rc = launcher->launch(sw, todo, opt);
  bool waited = lname == "local" || opt.wait;
  if (opt.report && !opt.dry_run && waited && rc != 130) {
    try {
      write_sweep_report(sw.dir, &registry);
      if (!opt.quiet) std::cerr << "sweep report: " << (sw.dir / "report" / "report.md").string() << "\n";
    } catch (const std::exception& e) {
      std::cerr << "warning: sweep report failed: " << e.what() << "\n";
    }
  }
  if (!opt.dry_run && !opt.quiet) std::cout << sw.dir.string() << "\n";
  if (rc == 0 && invalid > 0) rc = 1;
  return rc;
}

}  // namespace il
