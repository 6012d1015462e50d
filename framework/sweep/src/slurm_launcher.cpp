// The Slurm launcher: one sbatch array job, one array index per trial not yet done; each task
// runs `runner sweep SWEEP_DIR --trial K`.
#include <sys/wait.h>

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <iostream>
#include <sstream>

#include "il/error.h"
#include "il/files.h"
#include "il/sweep/manifest.h"
#include "launchers.h"
#include "provenance.h"
#include "util.h"

namespace il {

using nlohmann::json;
using namespace sweep_detail;

namespace {

std::string opt_str(const json& l, const char* k) {
  if (!l.contains(k)) return "";
  const json& v = l[k];
  return v.is_string() ? v.get<std::string>() : v.dump();
}

class SlurmLauncher : public Launcher {
 public:
  int launch(Sweep& sw, const std::vector<int>& todo, const SweepOptions& opt) override {
    if (todo.empty()) {
      std::cerr << "sweep " << sw.dir.string() << ": every trial is done; nothing to submit\n";
      return 0;
    }
    std::string script = slurm_script(sw, todo, opt);
    if (opt.dry_run) {
      std::cout << script;
      return 0;
    }
    fs::create_directories(sw.dir / "slurm");
    fs::path file = sw.dir / "sweep.sbatch";
    write_file_atomic(file, script);
    fs::permissions(file, fs::perms::owner_exec, fs::perm_options::add);
    std::string sbatch = opt_str(sw.spec.launcher, "sbatch");
    if (sbatch.empty()) sbatch = "sbatch";
    std::string cmd =
        shell_quote(sbatch) + " --parsable" + (opt.wait ? " --wait" : "") + " " + shell_quote(file.string());
    // Mark the trials queued before submitting: with --wait the tasks start (and update the
    // manifest) before sbatch returns.
    update_manifest(sw.dir, [&](json& m) {
      for (int k : todo)
        if (json* r = find_trial(m, k)) (*r)["status"] = "queued";
    });
    if (!opt.quiet)
      std::cerr << "sweep " << sw.dir.string() << ": submitting " << todo.size() << " trial(s): " << cmd << "\n";
    FILE* p = ::popen((cmd + " 2>&1").c_str(), "r");
    if (!p) throw Error("cannot run " + sbatch);
    std::string out;
    char buf[512];
    std::size_t n;
    while ((n = std::fread(buf, 1, sizeof buf, p)) > 0) out.append(buf, n);
    int st = ::pclose(p);
    int code = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
    std::string job;
    {
      std::stringstream ss(out);
      std::string l;
      while (std::getline(ss, l)) {
        l = trim(l);
        if (!l.empty() && std::isdigit(static_cast<unsigned char>(l[0]))) job = l.substr(0, l.find(';'));
      }
    }
    if (job.empty()) {
      update_manifest(sw.dir, [&](json& m) {
        for (int k : todo)
          if (json* r = find_trial(m, k); r && r->value("status", "") == "queued") (*r)["status"] = "pending";
      });
      throw Error("sbatch failed (exit " + std::to_string(code) + "): " + trim(out));
    }
    update_manifest(sw.dir, [&](json& m) {
      m["slurm"]["jobs"].push_back(
          {{"job_id", job}, {"submitted", detail::utc_now()}, {"trials", todo}, {"script", file.string()}});
      for (int k : todo)
        if (json* r = find_trial(m, k); r && r->value("status", "") == "queued") (*r)["slurm_job_id"] = job;
    });
    std::cout << job << "\n";
    if (!opt.quiet) {
      if (opt.wait)
        std::cerr << "slurm job " << job << " finished (sbatch exit " << code << ")\n";
      else
        std::cerr << "submitted slurm array job " << job << " (squeue -j " << job
                  << "); when it is done: runner report " << sw.dir.string() << "\n";
    }
    if (!opt.wait) return 0;
    // sbatch --wait: the job is over; trials still queued never ran (cancelled, node failure).
    int failed = 0;
    update_manifest(sw.dir, [&](json& m) {
      for (int k : todo)
        if (json* r = find_trial(m, k)) {
          std::string s = r->value("status", "");
          if (s == "queued" || s == "running") {
            if (trial_run_complete(sw.dir / ("trial_" + std::to_string(k))))
              (*r)["status"] = "done";
            else {
              (*r)["status"] = "failed";
              (*r)["error"] = "the slurm task ended without recording the trial (see " + (sw.dir / "slurm").string() +
                              "/" + job + "_" + std::to_string(k) + ".out)";
            }
          }
          if (r->value("status", "") != "done") ++failed;
        }
    });
    return failed ? 1 : 0;
  }
};

}  // namespace

std::string slurm_array_ranges(const std::vector<int>& indices) {
  std::vector<int> v = indices;
  std::sort(v.begin(), v.end());
  v.erase(std::unique(v.begin(), v.end()), v.end());
  std::string s;
  for (std::size_t i = 0; i < v.size();) {
    std::size_t j = i;
    while (j + 1 < v.size() && v[j + 1] == v[j] + 1) ++j;
    if (!s.empty()) s += ",";
    s += std::to_string(v[i]);
    if (j > i) s += "-" + std::to_string(v[j]);
    i = j + 1;
  }
  return s;
}

// Every value written into the sbatch script must stay on its line: a newline (from a file or
// experiment name, or an option) would start a line of its own, which bash would run.
static void check_script_value(const std::string& what, const std::string& v) {
  for (unsigned char c : v)
    if (c < 0x20 || c == 0x7f)
      throw Error("slurm launcher: " + what + " contains a control character (e.g. a newline), which is not " +
                  "allowed in the batch script: '" + printable(v) + "'");
}

std::string slurm_script(const Sweep& sw, const std::vector<int>& trials, const SweepOptions& opt) {
  const json& l = sw.spec.launcher;
  check_script_value("the sweep id", sw.id);
  check_script_value("the sweep directory", sw.dir.string());
  for (const char* k :
       {"job_name", "max_parallel", "cpus", "mem", "time", "partition", "account", "qos", "gpus", "runner"})
    check_script_value(k, opt_str(l, k));
  for (const char* k : {"sbatch_args", "setup"})
    if (l.contains(k) && l[k].is_array())
      for (const auto& a : l[k]) check_script_value(k, a.is_string() ? a.get<std::string>() : a.dump());
  check_script_value("the runner path", opt.runner.string());
  for (const auto& p : opt.plugin_dirs) check_script_value("--plugin-path", p.string());
  std::ostringstream s;
  s << "#!/bin/bash\n";
  s << "# Slurm array job for sweep " << sw.id << " (" << trials.size() << " of " << sw.spec.trials.size()
    << " trial(s)), written by `runner sweep`.\n";
  s << "# One array index per trial; each task runs `runner sweep SWEEP_DIR --trial K`, which records\n";
  s << "# the trial in " << (sw.dir / "sweep.json").string() << ".\n";
  std::string name = opt_str(l, "job_name");
  s << "#SBATCH --job-name=" << (name.empty() ? "sweep-" + sw.spec.name : name) << "\n";
  std::string array = slurm_array_ranges(trials);
  std::string throttle = opt_str(l, "max_parallel");
  int par = opt.parallel > 0 ? opt.parallel : 0;
  if (par > 0) throttle = std::to_string(par);
  if (!throttle.empty()) array += "%" + throttle;
  s << "#SBATCH --array=" << array << "\n";
  std::string cpus = opt_str(l, "cpus");
  s << "#SBATCH --cpus-per-task=" << (cpus.empty() ? std::to_string(sw.trial_threads) : cpus) << "\n";
  if (auto v = opt_str(l, "mem"); !v.empty()) s << "#SBATCH --mem=" << v << "\n";
  if (auto v = opt_str(l, "time"); !v.empty()) s << "#SBATCH --time=" << v << "\n";
  if (auto v = opt_str(l, "partition"); !v.empty()) s << "#SBATCH --partition=" << v << "\n";
  if (auto v = opt_str(l, "account"); !v.empty()) s << "#SBATCH --account=" << v << "\n";
  if (auto v = opt_str(l, "qos"); !v.empty()) s << "#SBATCH --qos=" << v << "\n";
  if (auto v = opt_str(l, "gpus"); !v.empty()) s << "#SBATCH --gpus-per-task=" << v << "\n";
  s << "#SBATCH --output=" << (sw.dir / "slurm").string() << "/%A_%a.out\n";
  if (l.contains("sbatch_args") && l["sbatch_args"].is_array())
    for (const auto& a : l["sbatch_args"]) s << "#SBATCH " << a.get<std::string>() << "\n";
  s << "set -euo pipefail\n";
  if (l.contains("setup") && l["setup"].is_array())
    for (const auto& a : l["setup"]) s << a.get<std::string>() << "\n";
  fs::path runner = opt_str(l, "runner").empty() ? opt.runner : fs::path(opt_str(l, "runner"));
  s << "exec " << shell_quote(runner.string()) << " sweep " << shell_quote(sw.dir.string())
    << " --trial \"$SLURM_ARRAY_TASK_ID\"";
  for (const auto& p : opt.plugin_dirs) s << " --plugin-path " << shell_quote(fs::absolute(p).string());
  s << "\n";
  return s.str();
}

std::unique_ptr<Launcher> sweep_detail::make_slurm_launcher() { return std::make_unique<SlurmLauncher>(); }

}  // namespace il
