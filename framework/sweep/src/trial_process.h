// One trial as a process (internal to il_sweep): start it with its output appended to
// trial_K/runner.out, record it running in the manifest, and record how it ended.
#pragma once
#include <sys/types.h>

#include <chrono>
#include <filesystem>
#include <string>
#include <vector>

#include "il/sweep/sweep.h"

namespace il::sweep_detail {

struct TrialStart {
  fs::path run_dir, out;
  std::size_t out_offset = 0;
  std::chrono::steady_clock::time_point t0;
};

// Forks and execs argv (the trial dies with its parent: PR_SET_PDEATHSIG); returns the pid.
pid_t spawn_trial(const std::vector<std::string>& argv, const fs::path& out_file);
// Moves an unfinished earlier attempt to .attempts/, writes the command line into runner.out and
// marks the trial running in the manifest.
TrialStart begin_trial(const Sweep& sw, const SweepTrial& t, const std::vector<std::string>& argv);
// Records a finished trial process (waitpid status); returns true when the trial is done.
bool finish_trial(const Sweep& sw, const SweepTrial& t, const TrialStart& s, int wait_status, std::string* message,
                  bool interrupted = false);

}  // namespace il::sweep_detail
