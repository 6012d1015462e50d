// Faults: a run killed with SIGKILL at many points (before an atomic rename: every state,
// summary, checkpoint, dataset and policy commit; in the middle of a write: metrics records,
// checkpoint files, datasets) and then resumed ends with the metrics, summary, progress.csv and
// TensorBoard records of the uninterrupted run, and no temporary file. A full disk (a small
// tmpfs) fails the run with a clear error; once space is back, resume completes it to the same
// numbers. The kills come from kill_shim.c, preloaded into the runner.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <set>
#include <string>
#include <vector>

#include "il/files.h"
#include "il_test/log_files.h"
#include "il_test/support.h"
#include "run_numbers.h"

namespace fs = std::filesystem;
using namespace il::test;

namespace {

// Every stage kind of the framework's plugins: PPO (checkpoints after each iteration), an
// evaluator, CEM, collect, BC, DAgger.
const char* kPointMassStudy = R"(experiment: kill_pm
seed: 3
threads: 2
env: {plugin: point_mass, max_steps: 40}
stages: [ppo, eval_ppo, cem, demos, bc, dagger, eval_dagger]
ppo:
  plugin: ppo
  policy: {plugin: mlp_actor_critic}
  total_timesteps: 2048
  n_envs: 4
  n_steps: 128
  batch_size: 128
  n_epochs: 2
  checkpoint_every: 1
eval_ppo: {plugin: evaluator, checkpoint: "@ppo/policy", seeds: "1000:1003"}
cem: {plugin: cem, policy: {plugin: linear}, iterations: 3, population: 8, episodes: 1}
demos: {plugin: collect, policy: {plugin: reach_controller}, seeds: "0:4"}
bc: {plugin: bc, dataset: "@demos/dataset", policy: {plugin: mlp, layers: [16]}, epochs: 3}
dagger:
  plugin: dagger
  dataset: "@demos/dataset"
  policy: {plugin: mlp, layers: [16]}
  expert: {plugin: reach_controller}
  rounds: 2
  episodes_per_round: 2
  seeds: "100:104"
  bc_epochs: 2
  epochs: 2
  eval_seeds: "1000:1002"
  shift_seeds: "2000:2002"
  reserve_episode_steps: 40
eval_dagger: {plugin: evaluator, checkpoint: "@dagger/policy", seeds: "1000:1003"}
)";

const char* kCarRacingStudy = R"(experiment: kill_cr
seed: 1
threads: 2
env: {plugin: car_racing, max_episode_steps: 20}
stages: [demos, bc, dagger, eval_dagger]
demos: {plugin: collect, policy: {plugin: car_racing_pilot}, seeds: "0:2"}
bc: {plugin: bc, dataset: "@demos/dataset", policy: {plugin: cnn}, epochs: 1, val_fraction: 0.5}
dagger:
  plugin: dagger
  dataset: "@demos/dataset"
  checkpoint: "@bc/policy"
  expert: {plugin: car_racing_pilot}
  val_fraction: 0.5
  rounds: 1
  episodes_per_round: 1
  epochs: 1
  eval_seeds: "1000000:1000001"
  shift_seeds: "3000000:3000001"
  evaluate_initial: false
  reserve_episode_steps: 20
eval_dagger: {plugin: evaluator, checkpoint: "@dagger/policy", seeds: "1000000:1000001"}
)";

// Under the asan preset the preloaded shim comes before the ASan runtime in the library list,
// which ASan refuses unless told that this order is intended (the variable is ignored otherwise).
std::string with_shim(const std::string& env, const std::string& args) {
  return "env LD_PRELOAD=" + shell_quote(IL_TEST_KILL_SHIM) +
         " \"ASAN_OPTIONS=${ASAN_OPTIONS:+$ASAN_OPTIONS:}verify_asan_link_order=0\" " + env + " " +
         shell_quote(runner()) + " " + args;
}

// The write_file_atomic / AtomicFile temporaries (".<name>.tmp.<pid>.<n>") under `dir`.
std::vector<fs::path> temporaries(const fs::path& dir) {
  std::vector<fs::path> out;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    const std::string n = e.path().filename().string();
    if (n.find(".tmp.") != std::string::npos) out.push_back(e.path());
  }
  return out;
}

// `n` distinct points spread evenly over 1..total.
std::vector<long> spread(long total, int n) {
  std::set<long> s;
  for (int i = 0; i < n; ++i) s.insert(1 + (total - 1) * i / std::max(1, n - 1));
  return {s.begin(), s.end()};
}

// Finishes a killed run the way a user would: `runner resume`, or the same command again when
// the kill came before the run had recorded anything.
CommandResult finish(const fs::path& spec, const fs::path& run) {
  if (!fs::exists(run / "state.json"))
    return run_runner(shell_quote(spec.string()) + " --run-dir " + shell_quote(run.string()));
  return run_runner("resume " + shell_quote(run.string()));
}

// interrupt: a Ctrl-C (SIGINT) at each point instead of SIGKILL. The run must stop with its clear
// "interrupted" error (an exit status below 128) and resume to the same numbers: a stage stopped
// part way writes no output of its own (bc, dagger) or resumes from its checkpoint (ppo).
void kill_everywhere_and_resume(const std::string& spec_text, int rename_points, int write_points,
                                bool interrupt = false) {
  TempDir d("il_kill");
  const fs::path spec = d / "spec.yaml";
  write_text(spec, spec_text);
  const std::string args = shell_quote(spec.string()) + " --run-dir ";
  auto r = run_runner(args + shell_quote((d / "reference").string()));
  ASSERT_EQ(r.status, 0) << r.output;
  const RunNumbers reference = read_numbers(d / "reference");
  expect_sinks_equal_jsonl(d / "reference");

  // How many renames and file writes a whole run makes: the kill points are spread over them.
  const fs::path counts = d / "counts.txt";
  r = run_command(
      with_shim("IL_KILL_COUNT=" + shell_quote(counts.string()), args + shell_quote((d / "count").string())));
  ASSERT_EQ(r.status, 0) << r.output;
  long renames = 0, writes = 0;
  {
    std::ifstream in(counts);
    std::string what;
    long n = 0;
    while (in >> what >> n) (what == "rename" ? renames : writes) = n;
  }
  ASSERT_GT(renames, 10);
  ASSERT_GT(writes, 10);

  std::vector<std::pair<std::string, long>> points;
  for (long k : spread(renames, rename_points)) points.emplace_back("rename", k);
  for (long k : spread(writes, write_points)) points.emplace_back("write", k);
  int killed = 0;
  for (const auto& [kind, k] : points) {
    const std::string at = kind + ":" + std::to_string(k);
    SCOPED_TRACE("killed at " + at + " of " + std::to_string(renames) + " renames / " + std::to_string(writes) +
                 " writes");
    const fs::path run = d / ("killed_" + kind + "_" + std::to_string(k));
    r = run_command(with_shim(std::string(interrupt ? "IL_KILL_SIGNAL=INT " : "") + "IL_KILL_AT=" + at,
                              args + shell_quote(run.string())));
    if (r.status == 0) continue;             // the point lay past the end of this run (counts vary a little)
    if (interrupt && r.status != 128 + 2) {  // 130: the Ctrl-C came before the run's handler was set
      ASSERT_GT(r.status, 0) << r.output;
      ASSERT_LT(r.status, 128) << r.output;
      ASSERT_NE(r.output.find("interrupted (Ctrl-C)"), std::string::npos) << r.output;
      ASSERT_EQ(r.output.find("terminate called"), std::string::npos) << r.output;
    } else if (!interrupt) {
      ASSERT_TRUE(r.status == -1 || r.status == 128 + 9) << "expected death by SIGKILL:\n" << r.output;
    }
    ++killed;
    r = finish(spec, run);
    ASSERT_EQ(r.status, 0) << r.output;
    expect_identical(reference, read_numbers(run));
    expect_sinks_equal_jsonl(run, 2);
    EXPECT_EQ(temporaries(run), std::vector<fs::path>{});
  }
  EXPECT_GE(killed, (rename_points + write_points) * 3 / 4);
}

TEST(KillResume, PointMassStudyKilledAt24PointsResumesToTheUninterruptedNumbers) {
  kill_everywhere_and_resume(kPointMassStudy, 14, 10);
}

TEST(KillResume, CarRacingStudyKilledAt6PointsResumesToTheUninterruptedNumbers) {
  kill_everywhere_and_resume(kCarRacingStudy, 3, 3);
}

TEST(KillResume, PointMassStudyInterruptedAt10PointsResumesToTheUninterruptedNumbers) {
  kill_everywhere_and_resume(kPointMassStudy, 4, 6, true);
}

// Full disk: the study on a tmpfs of a fraction of what it needs, in a private mount namespace
// (`unshare`; skipped where the machine does not allow one). The run must fail with a clear
// error (exit status below 128, "No space left"), leave no temporary file, and complete to the
// reference numbers once the tmpfs has grown.
TEST(KillResume, FullDiskFailsClearlyAndResumesOnceSpaceIsBack) {
  if (run_command("unshare -rm true").status != 0 && run_command("unshare -m true").status != 0)
    GTEST_SKIP() << "no mount namespaces here (unshare -m fails): the full-disk case cannot be staged";
  const std::string unshare = run_command("unshare -rm true").status == 0 ? "unshare -rm" : "unshare -m";
  TempDir d("il_full");
  const fs::path spec = d / "spec.yaml";
  write_text(spec, kPointMassStudy);
  auto r = run_runner(shell_quote(spec.string()) + " --run-dir " + shell_quote((d / "reference").string()));
  ASSERT_EQ(r.status, 0) << r.output;
  const RunNumbers reference = read_numbers(d / "reference");
  std::uintmax_t need = 0;
  for (const auto& e : fs::recursive_directory_iterator(d / "reference"))
    if (e.is_regular_file()) need += (e.file_size() + 4095) / 4096 * 4096;

  for (int percent : {5, 20, 40, 60, 80}) {
    SCOPED_TRACE(std::to_string(percent) + " % of the " + std::to_string(need / 1024) + " KiB the run needs");
    const fs::path mnt = d / ("mnt" + std::to_string(percent)), out = d / ("out" + std::to_string(percent));
    fs::create_directories(mnt);
    fs::create_directories(out);
    const std::uintmax_t size_k = std::max<std::uintmax_t>(need * percent / 100 / 1024, 16);
    const std::string run = (mnt / "run").string(), q = shell_quote(run);
    // One shell in the namespace: the tmpfs lives only as long as it does.
    const std::string script =
        "set -u; mount -t tmpfs -o size=" + std::to_string(size_k) + "k tmpfs " + shell_quote(mnt.string()) +
        " || exit 90; " + shell_quote(runner()) + " " + shell_quote(spec.string()) + " --run-dir " + q + " > " +
        shell_quote((out / "full.txt").string()) + " 2>&1; echo $? > " + shell_quote((out / "full_status").string()) +
        "; find " + q + " -name '*.tmp.*' > " + shell_quote((out / "temporaries").string()) +
        "; mount -o remount,size=" + std::to_string(need / 1024 * 4 + 4096) + "k " + shell_quote(mnt.string()) +
        " || exit 91; " + "if [ -f " + shell_quote(run + "/state.json") + " ]; then " + shell_quote(runner()) +
        " resume " + q + "; else " + shell_quote(runner()) + " " + shell_quote(spec.string()) + " --run-dir " + q +
        "; fi > " + shell_quote((out / "resume.txt").string()) + " 2>&1; echo $? > " +
        shell_quote((out / "resume_status").string()) + "; cp -r " + q + " " + shell_quote((out / "run").string());
    r = run_command(unshare + " sh -c " + shell_quote(script));
    ASSERT_EQ(r.status, 0) << r.output;
    const int full_status = std::stoi(read_text(out / "full_status"));
    const std::string full_output = read_text(out / "full.txt");
    EXPECT_GT(full_status, 0) << full_output;
    EXPECT_LT(full_status, 128) << full_output;
    EXPECT_NE(full_output.find("No space left"), std::string::npos) << full_output;
    EXPECT_EQ(full_output.find("terminate called"), std::string::npos) << full_output;
    EXPECT_EQ(read_text(out / "temporaries"), "");
    ASSERT_EQ(std::stoi(read_text(out / "resume_status")), 0) << read_text(out / "resume.txt");
    RunNumbers resumed = read_numbers(out / "run");
    // The copy lives elsewhere: its paths name the tmpfs.
    resumed.summary = without_timing(resumed.summary, run);
    RunNumbers ref = reference;
    expect_identical(ref, resumed);
  }
}

}  // namespace
