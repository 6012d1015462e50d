// A trial process: start, record as running, record how it ended; and one trial run in the
// foreground (`runner sweep DIR --trial K`, what each array task does).
#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <iostream>
#include <sstream>

#include "il/error.h"
#include "il/files.h"
#include "il/sweep/manifest.h"
#include "provenance.h"
#include "trial_process.h"
#include "util.h"

namespace il {

using nlohmann::json;

namespace sweep_detail {

namespace {

std::string last_error_lines(const fs::path& out_file, std::size_t from) {
  std::string text;
  try {
    text = read_file(out_file);
  } catch (...) {
    return "";
  }
  if (from < text.size()) text = text.substr(from);
  std::vector<std::string> lines, errors;
  std::stringstream ss(text);
  std::string l;
  while (std::getline(ss, l)) {
    if (trim(l).empty()) continue;
    lines.push_back(l);
    if (l.rfind("error:", 0) == 0) errors.push_back(l.substr(6));
  }
  std::string r;
  if (!errors.empty())
    r = trim(errors.back());
  else {
    for (std::size_t i = lines.size() > 3 ? lines.size() - 3 : 0; i < lines.size(); ++i)
      r += (r.empty() ? "" : "\n") + lines[i];
  }
  if (r.size() > 2000) r = r.substr(0, 2000) + "...";
  return r;
}

}  // namespace

pid_t spawn_trial(const std::vector<std::string>& argv, const fs::path& out_file) {
  std::vector<char*> cargv;
  for (const auto& a : argv) cargv.push_back(const_cast<char*>(a.c_str()));
  cargv.push_back(nullptr);
  pid_t parent = ::getpid();
  pid_t pid = ::fork();
  if (pid < 0) throw Error("fork failed");
  if (pid == 0) {
    ::prctl(PR_SET_PDEATHSIG, SIGTERM);  // a killed sweep takes its trials with it
    if (::getppid() != parent) ::_exit(127);
    int fd = ::open(out_file.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
    int null = ::open("/dev/null", O_RDONLY);
    if (fd >= 0) {
      ::dup2(fd, 1);
      ::dup2(fd, 2);
    }
    if (null >= 0) ::dup2(null, 0);
    ::signal(SIGINT, SIG_DFL);
    ::signal(SIGTERM, SIG_DFL);
    ::execv(cargv[0], cargv.data());
    std::fprintf(stderr, "error: cannot execute %s\n", cargv[0]);
    ::_exit(127);
  }
  return pid;
}

TrialStart begin_trial(const Sweep& sw, const SweepTrial& t, const std::vector<std::string>& argv) {
  TrialStart s;
  s.run_dir = sw.dir / ("trial_" + std::to_string(t.index));
  if (fs::exists(s.run_dir / "state.json")) {
    // An earlier, unfinished attempt: keep it for diagnosis under .attempts/ and start afresh.
    fs::path keep = sw.dir / ".attempts";
    fs::create_directories(keep);
    fs::path dst;
    for (int k = 1; fs::exists(dst = keep / ("trial_" + std::to_string(t.index) + "." + std::to_string(k))); ++k) {}
    fs::rename(s.run_dir, dst);
  }
  fs::create_directories(s.run_dir);
  s.out = s.run_dir / "runner.out";
  std::error_code ec;
  s.out_offset = fs::exists(s.out) ? static_cast<std::size_t>(fs::file_size(s.out, ec)) : 0;
  {
    std::string cmd;
    for (const auto& a : argv) cmd += (cmd.empty() ? "" : " ") + shell_quote(a);
    FILE* f = std::fopen(s.out.c_str(), "a");
    if (f) {
      std::fprintf(f, "=== %s on %s: %s\n", detail::utc_now().c_str(), detail::host_name().c_str(), cmd.c_str());
      std::fclose(f);
    }
    s.out_offset = fs::exists(s.out) ? static_cast<std::size_t>(fs::file_size(s.out, ec)) : 0;
  }
  s.t0 = std::chrono::steady_clock::now();
  auto env = [](const char* k) { return std::string(std::getenv(k) ? std::getenv(k) : ""); };
  std::string job = env("SLURM_ARRAY_JOB_ID").empty() ? env("SLURM_JOB_ID") : env("SLURM_ARRAY_JOB_ID");
  std::string task = env("SLURM_ARRAY_TASK_ID");
  update_manifest(sw.dir, [&](json& m) {
    if (json* r = find_trial(m, t.index)) {
      (*r)["status"] = "running";
      (*r)["error"] = nullptr;
      (*r)["attempts"] = r->value("attempts", 0) + 1;
      (*r)["started"] = detail::utc_now();
      (*r)["host"] = detail::host_name();
      if (!job.empty()) (*r)["slurm_job_id"] = job;
      if (!task.empty()) (*r)["slurm_task_id"] = task;
      r->erase("finished");
    }
  });
  return s;
}

bool finish_trial(const Sweep& sw, const SweepTrial& t, const TrialStart& s, int wait_status, std::string* message,
                  bool interrupted) {
  double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - s.t0).count();
  bool exited = WIFEXITED(wait_status);
  int code = exited ? WEXITSTATUS(wait_status) : -1;
  bool done = exited && code == 0 && trial_run_complete(s.run_dir);
  json objective = nullptr;
  json summary;
  if (fs::exists(s.run_dir / "summary.json")) {
    try {
      summary = json::parse(read_file(s.run_dir / "summary.json"));
      objective = objective_value(summary, sw.spec.objective);
    } catch (...) {}
  }
  std::string err;
  if (!done) {
    if (interrupted)
      err = "interrupted (the sweep was stopped); re-run the sweep to resume it";
    else if (WIFSIGNALED(wait_status))
      err = "killed by signal " + std::to_string(WTERMSIG(wait_status));
    std::string lines = err.empty() ? last_error_lines(s.out, s.out_offset) : "";
    if (!lines.empty()) err = lines;
    if (err.empty()) err = "exit status " + std::to_string(code);
  }
  update_manifest(sw.dir, [&](json& m) {
    if (json* r = find_trial(m, t.index)) {
      (*r)["status"] = done ? "done" : "failed";
      (*r)["error"] = done ? json(nullptr) : json(err);
      (*r)["exit_code"] = code;
      (*r)["objective"] = objective.is_number() ? objective : json(nullptr);
      (*r)["finished"] = detail::utc_now();
      (*r)["wall_time_s"] = wall;
    }
  });
  if (message) {
    char b[64];
    std::snprintf(b, sizeof b, "%.1f s", wall);
    *message = done ? std::string("done in ") + b + (objective.is_number() ? ", objective " + objective.dump() : "")
                    : "FAILED after " + std::string(b) + ": " + err;
  }
  return done;
}

}  // namespace sweep_detail

int run_sweep_trial(const Sweep& sw, int index, const SweepOptions& opt) {
  const SweepTrial* t = nullptr;
  for (const auto& e : sw.spec.trials)
    if (e.index == index) t = &e;
  if (!t)
    throw Error(sw.dir.string() + ": no trial " + std::to_string(index) + " (the sweep has " +
                std::to_string(sw.spec.trials.size()) + ")");
  json m = read_manifest(sw.dir);
  json* rec = find_trial(m, index);
  if (rec && rec->value("status", "") == "invalid") {
    std::cerr << "trial " << index << ": " << rec->value("error", "") << "\n";
    return 1;
  }
  fs::path run_dir = sw.dir / ("trial_" + std::to_string(index));
  if (trial_run_complete(run_dir)) {
    update_manifest(sw.dir, [&](json& mm) {
      if (json* r = find_trial(mm, index); r && r->value("status", "") != "done") (*r)["status"] = "done";
    });
    std::cerr << "trial " << index << ": already done\n";
    return 0;
  }
  auto argv = sw.trial_command(*t, opt);
  sweep_detail::TrialStart s = sweep_detail::begin_trial(sw, *t, argv);
  pid_t pid = sweep_detail::spawn_trial(argv, s.out);
  int st = 0;
  while (::waitpid(pid, &st, 0) < 0 && errno == EINTR) {}
  std::string msg;
  bool done = sweep_detail::finish_trial(sw, *t, s, st, &msg);
  std::cerr << "trial " << index << " " << msg << "\n";
  return done ? 0 : 1;
}

}  // namespace il
