// The local launcher: trial processes on this machine, a bounded number at a time; Ctrl-C or
// SIGTERM stops the running trials and records them interrupted.
#include <signal.h>
#include <sys/wait.h>

#include <algorithm>
#include <chrono>
#include <iostream>
#include <map>
#include <thread>

#include "il/threadpool.h"
#include "launchers.h"
#include "trial_process.h"
#include "util.h"

namespace il::sweep_detail {

namespace {

volatile sig_atomic_t g_sweep_stop = 0;
void on_stop(int) { g_sweep_stop = 1; }

class LocalLauncher : public Launcher {
 public:
  int launch(Sweep& sw, const std::vector<int>& todo, const SweepOptions& opt) override {
    int parallel = opt.parallel > 0 ? opt.parallel : sw.spec.parallel;
    if (parallel <= 0) parallel = std::max(1, hardware_threads() / std::max(1, sw.trial_threads));
    if (opt.dry_run) {
      for (int k : todo) {
        std::string cmd;
        for (const auto& a : sw.trial_command(sw.spec.trials[k], opt)) cmd += (cmd.empty() ? "" : " ") + shell_quote(a);
        std::cout << cmd << "\n";
      }
      return 0;
    }
    if (!opt.quiet)
      std::cerr << "sweep " << sw.dir.string() << ": " << todo.size() << " trial(s) to run, " << parallel
                << " at a time (" << sw.trial_threads << " thread(s) each)\n";
    g_sweep_stop = 0;
    struct sigaction sa {
    }, old_int{}, old_term{};
    sa.sa_handler = on_stop;
    sigemptyset(&sa.sa_mask);
    ::sigaction(SIGINT, &sa, &old_int);
    ::sigaction(SIGTERM, &sa, &old_term);
    std::map<pid_t, std::pair<int, TrialStart>> running;
    std::size_t next = 0, finished = 0;
    int failures = 0;
    bool stopping = false;
    while (next < todo.size() || !running.empty()) {
      if (g_sweep_stop && !stopping) {
        stopping = true;
        std::cerr << "sweep: interrupted; stopping " << running.size() << " running trial(s)\n";
        for (auto& [pid, _] : running) ::kill(pid, SIGTERM);
      }
      while (!stopping && next < todo.size() && static_cast<int>(running.size()) < parallel) {
        const SweepTrial& t = sw.spec.trials[todo[next++]];
        auto argv = sw.trial_command(t, opt);
        TrialStart s = begin_trial(sw, t, argv);
        pid_t pid = spawn_trial(argv, s.out);
        running.emplace(pid, std::make_pair(t.index, s));
      }
      if (stopping && running.empty()) break;
      int st = 0;
      pid_t pid = ::waitpid(-1, &st, WNOHANG);
      if (pid <= 0) {
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
        continue;
      }
      auto it = running.find(pid);
      if (it == running.end()) continue;
      std::string msg;
      bool ok = finish_trial(sw, sw.spec.trials[it->second.first], it->second.second, st, &msg, stopping);
      if (!ok) ++failures;
      ++finished;
      if (!opt.quiet)
        std::cerr << "[" << finished << "/" << todo.size() << "] trial " << it->second.first << " " << msg << "\n";
      running.erase(it);
    }
    ::sigaction(SIGINT, &old_int, nullptr);
    ::sigaction(SIGTERM, &old_term, nullptr);
    if (stopping) return 130;
    return failures ? 1 : 0;
  }
};

}  // namespace

std::unique_ptr<Launcher> make_local_launcher() { return std::make_unique<LocalLauncher>(); }

}  // namespace il::sweep_detail
