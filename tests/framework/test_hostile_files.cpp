// Files read back that are not regular files: each input the runner reads (spec, the run's
// state.json and spec.yaml, summary.json and metrics.jsonl for reports, policy.json, datasets,
// plugin libraries) given as a FIFO, a character device (/dev/zero), a directory or a symlink loop
// is an error naming the file and what it is, an exit status below 128, never a hang. Paths read
// back from run files stay inside the run directory (il::inside_dir). model.pt is in nn_tests.
//
// A regression must fail, not hang ctest or fill the memory: the runner runs under `timeout` and a
// memory limit (/dev/zero read to its end never ends), in-process reads under a memory cap, and a
// writer unblocks an in-process read of a FIFO after a while.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <functional>
#include <future>
#include <nlohmann/json.hpp>

#include "il/checkpoint.h"
#include "il/dataset.h"
#include "il/error.h"
#include "il/files.h"
#include "il/registry.h"
#include "il_test/support.h"

namespace fs = std::filesystem;
using namespace il::test;
using nlohmann::json;

namespace {

// The four file classes, each made at a path (which must not exist yet).
struct Special {
  const char* kind;  // as the error message says it
  std::function<void(const fs::path&)> make;
};
const std::vector<Special>& specials() {
  static const std::vector<Special> s = {
      {"a FIFO", [](const fs::path& p) { ASSERT_EQ(::mkfifo(p.c_str(), 0644), 0) << p; }},
      {"a character device", [](const fs::path& p) { fs::create_symlink("/dev/zero", p); }},
      {"a directory", [](const fs::path& p) { fs::create_directories(p); }},
      {"a symlink loop", [](const fs::path& p) { fs::create_symlink(p.filename(), p); }},
  };
  return s;
}

// Replaces whatever is at `p` (a symlink itself, never its target) by `s`.
void replace_with(const fs::path& p, const Special& s) {
  fs::remove_all(p);
  s.make(p);
}

// The runner with a time limit (a FIFO that blocks it ends as exit 124) and a memory limit.
CommandResult run_guarded(const std::string& args) {
#if defined(__SANITIZE_ADDRESS__)
  // ASan reserves terabytes of address space for its shadow at start: no `ulimit -v` there.
  const std::string memory_limit;
#else
  const std::string memory_limit = "ulimit -v 3000000; ";
#endif
  return run_command(memory_limit + "timeout -k 5 20 " + shell_quote(runner()) + " " + args);
}

bool has(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

// The runner's output names `file` and says it is `kind`, and it exited with `status`.
void expect_refused(const CommandResult& r, int status, const std::string& file, const std::string& kind) {
  EXPECT_EQ(r.status, status) << r.output;  // not 124: the timeout
  EXPECT_TRUE(has(r.output, file)) << "the message does not name " << file << ":\n" << r.output;
  EXPECT_TRUE(has(r.output, "it is " + kind)) << "the message does not say " << kind << ":\n" << r.output;
}

// Caps the process's address space at its current size + 2 GiB while it lives, so that a
// regressed reader of /dev/zero ends in std::bad_alloc instead of filling the machine's memory.
class MemoryCap {
 public:
  MemoryCap() {
    ::getrlimit(RLIMIT_AS, &old_);
    long pages = 0;
    if (FILE* f = std::fopen("/proc/self/statm", "r")) {
      if (std::fscanf(f, "%ld", &pages) != 1) pages = 0;
      std::fclose(f);
    }
    rlimit cap = old_;
    cap.rlim_cur = static_cast<rlim_t>(pages) * static_cast<rlim_t>(::sysconf(_SC_PAGESIZE)) + (rlim_t{2} << 30);
    if (old_.rlim_cur == RLIM_INFINITY || cap.rlim_cur < old_.rlim_cur) ::setrlimit(RLIMIT_AS, &cap);
  }
  ~MemoryCap() { ::setrlimit(RLIMIT_AS, &old_); }
  MemoryCap(const MemoryCap&) = delete;
  MemoryCap& operator=(const MemoryCap&) = delete;

 private:
  rlimit old_{};
};

// The il::Error message of `read` (which reads `path`), or "(accepted)". Should the read block on
// a FIFO, the test fails after 20 s instead of hanging: a writer opening and closing the FIFO ends
// the reader's open and read. Should it read /dev/zero without end, it runs out of (capped) memory.
std::string error_of(const std::function<void()>& read, const fs::path& path) {
  MemoryCap cap;
  auto result = std::async(std::launch::async, [&]() -> std::string {
    try {
      read();
      return "(accepted)";
    } catch (const std::exception& e) {
      return e.what();
    }
  });
  if (result.wait_for(std::chrono::seconds(20)) != std::future_status::ready) {
    ADD_FAILURE() << path << ": the read blocked";
    while (result.wait_for(std::chrono::milliseconds(100)) != std::future_status::ready) {
      const int fd = ::open(path.c_str(), O_WRONLY | O_NONBLOCK);
      if (fd >= 0) ::close(fd);
    }
  }
  return result.get();
}

void expect_error(const std::string& message, const std::string& file, const std::string& kind) {
  EXPECT_TRUE(has(message, file)) << "the message does not name " << file << ": " << message;
  EXPECT_TRUE(has(message, "it is " + kind)) << "the message does not say " << kind << ": " << message;
}

const char* kSpec = R"(experiment: hostile_files
env: {plugin: point_mass, max_steps: 30}
stages: [train, trained]
train: {plugin: cem, iterations: 2, population: 6, episodes: 1}
trained: {plugin: evaluator, checkpoint: "@train/policy", seeds: "100:103"}
)";

}  // namespace

// ---- the guard itself ----

TEST(HostileFiles, ReadFileRefusesAFifoADeviceADirectoryAndALoopByName) {
  for (const auto& s : specials()) {
    SCOPED_TRACE(s.kind);
    TempDir d;
    const fs::path p = d / "input.json";
    s.make(p);
    expect_error(error_of([&] { il::read_file(p); }, p), "input.json", s.kind);
    expect_error(error_of([&] { il::check_input_file(p); }, p), "input.json", s.kind);
    EXPECT_EQ(il::special_file_kind(p), s.kind);
    EXPECT_TRUE(il::entry_exists(p));
  }
}

TEST(HostileFiles, ReadFileRefusesAFileOverItsLimitAndReadsOneAtIt) {
  TempDir d;
  write_text(d / "big.json", std::string(1000, 'x'));
  EXPECT_EQ(il::read_file(d / "big.json", 1000).size(), 1000u);
  const std::string m = error_of([&] { il::read_file(d / "big.json", 999); }, d / "big.json");
  EXPECT_TRUE(has(m, "big.json") && has(m, "more than the limit of 999 bytes")) << m;
  EXPECT_FALSE(il::entry_exists(d / "absent.json"));
  EXPECT_EQ(il::special_file_kind(d / "big.json"), "");
}

TEST(HostileFiles, InsideDirAcceptsARelativePathAndRefusesAbsoluteDotDotAndSymlinkEscapes) {
  TempDir d;
  const fs::path run = d / "run";
  fs::create_directories(run / "train" / "policy");
  fs::create_directories(d / "outside");
  fs::create_directory_symlink(d / "outside", run / "escape");
  fs::create_directory_symlink("train", run / "alias");
  EXPECT_EQ(il::inside_dir(run, "train/policy", "state.json: stage 'train'"), run / "train" / "policy");
  EXPECT_EQ(il::inside_dir(run, "alias/policy", "state.json: stage 'train'"), run / "alias" / "policy");
  EXPECT_EQ(il::inside_dir(run, "train/not_yet_written", "x"), run / "train" / "not_yet_written");
  const std::pair<const char*, const char*> bad[] = {
      {"", "is empty"},
      {"/etc/passwd", "absolute"},
      {"../outside", "'..'"},
      {"train/../../outside", "'..'"},
      {"escape", "outside through a symlink"},
      {"escape/file", "outside through a symlink"},
      {".", "the directory itself"},
  };
  for (const auto& [rel, why] : bad) {
    SCOPED_TRACE(rel);
    try {
      il::inside_dir(run, rel, "run/state.json: stage 'train' output 'policy'");
      ADD_FAILURE() << "accepted '" << rel << "'";
    } catch (const il::Error& e) {
      EXPECT_TRUE(has(e.what(), "run/state.json: stage 'train' output 'policy'")) << e.what();
      EXPECT_TRUE(has(e.what(), why)) << e.what();
    }
  }
}

// ---- each input kind ----

TEST(HostileFiles, SpecThatIsAFifoADeviceADirectoryOrALoopIsASpecErrorNotAHang) {
  for (const auto& s : specials()) {
    SCOPED_TRACE(s.kind);
    TempDir d;
    s.make(d / "spec.yaml");
    for (const char* cmd : {"validate ", ""})
      expect_refused(run_guarded(cmd + shell_quote((d / "spec.yaml").string()) +
                                 " results_dir=" + shell_quote((d / "results").string())),
                     2, "spec.yaml", s.kind);
    EXPECT_FALSE(fs::exists(d / "results"));
  }
}

TEST(HostileFiles, AnIncludeThatIsAFifoADeviceADirectoryOrALoopIsASpecErrorNotAHang) {
  for (const auto& s : specials()) {
    SCOPED_TRACE(s.kind);
    TempDir d;
    s.make(d / "part.yaml");
    write_text(d / "spec.yaml", std::string("include: part.yaml\n") + kSpec);
    auto r = run_guarded("validate " + shell_quote((d / "spec.yaml").string()));
    expect_refused(r, 2, "part.yaml", s.kind);
    EXPECT_TRUE(has(r.output, "spec.yaml:1:10") && has(r.output, "include")) << r.output;
  }
}

TEST(HostileFiles, IncludesOverTheSpecSizeLimitTogetherAreASpecError) {
  TempDir d;
  write_text(d / "part.yaml", "seed: 1\n");
  fs::resize_file(d / "part.yaml", 9u << 20);  // each below 16 MiB, together above
  write_text(d / "spec.yaml", std::string("include: [part.yaml, part.yaml]\n") + kSpec);
  auto r = run_guarded("validate " + shell_quote((d / "spec.yaml").string()));
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_TRUE(has(r.output, "part.yaml") && has(r.output, "more than the limit")) << r.output;
}

TEST(HostileFiles, SpecOverItsSizeLimitIsASpecError) {
  TempDir d;
  write_text(d / "spec.yaml", kSpec);
  fs::resize_file(d / "spec.yaml", 17u << 20);  // sparse: the size is what counts
  auto r = run_guarded("validate " + shell_quote((d / "spec.yaml").string()));
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_TRUE(has(r.output, "spec.yaml") && has(r.output, "more than the limit")) << r.output;
}

TEST(HostileFiles, RunFilesThatAreAFifoADeviceADirectoryOrALoopAreNamedOnResume) {
  TempDir d;
  write_text(d / "spec.yaml", kSpec);
  const fs::path run = d / "run";
  ASSERT_EQ(run_runner(shell_quote((d / "spec.yaml").string()) + " --run-dir " + shell_quote(run.string())).status, 0);
  for (const char* file : {"state.json", "spec.yaml"}) {
    const std::string good = read_text(run / file);
    for (const auto& s : specials()) {
      SCOPED_TRACE(std::string(file) + " as " + s.kind);
      replace_with(run / file, s);
      const int status = std::string(file) == "spec.yaml" ? 2 : 1;  // the spec is read as a spec: a spec error
      expect_refused(run_guarded("resume " + shell_quote(run.string()) + " --from trained"), status, file, s.kind);
      fs::remove_all(run / file);
      write_text(run / file, good);
    }
  }
  EXPECT_EQ(run_runner("resume " + shell_quote(run.string()) + " --from trained").status, 0);
}

// state.json's stage outputs become the artifacts later stages read on resume: each must be a
// relative path inside the run directory.
TEST(HostileFiles, StageOutputOfStateJsonPointingOutsideTheRunIsAnErrorOnResume) {
  TempDir d;
  write_text(d / "spec.yaml", kSpec);
  const fs::path run = d / "run";
  ASSERT_EQ(run_runner(shell_quote((d / "spec.yaml").string()) + " --run-dir " + shell_quote(run.string())).status, 0);
  const std::string good = read_text(run / "state.json");
  fs::create_symlink(d.path, run / "up");
  for (const std::string& bad :
       {std::string("../spec.yaml"), (d / "spec.yaml").string(), std::string("up/spec.yaml")}) {
    SCOPED_TRACE(bad);
    auto st = nlohmann::json::parse(good);
    st["stages"]["train"]["outputs"]["policy"] = bad;
    il::write_file_atomic(run / "state.json", st.dump());
    auto r = run_guarded("resume " + shell_quote(run.string()) + " --from trained");
    EXPECT_EQ(r.status, 1) << r.output;
    EXPECT_TRUE(has(r.output, "state.json") && has(r.output, "stage 'train' output 'policy'")) << r.output;
    EXPECT_TRUE(has(r.output, "expected a relative path inside")) << r.output;
  }
  il::write_file_atomic(run / "state.json", good);
  EXPECT_EQ(run_runner("resume " + shell_quote(run.string()) + " --from trained").status, 0);
}

TEST(HostileFiles, TraceScheduleThatIsAFifoADeviceADirectoryOrALoopIsAnErrorOfRunnerTrace) {
  for (const auto& s : specials()) {
    SCOPED_TRACE(s.kind);
    TempDir d;
    s.make(d / "schedule.json");
    expect_refused(run_guarded("trace point_mass --seed 0 --schedule " + shell_quote((d / "schedule.json").string()) +
                               " --out " + shell_quote((d / "out").string())),
                   1, "schedule.json", s.kind);
  }
}

// The files a resumed run appends to: opened without blocking and without following a symlink
// (which could lead the appends outside the run directory).
TEST(HostileFiles, AppendedRunFilesThatAreAFifoADeviceADirectoryOrALoopAreNamedOnResume) {
  TempDir d;
  write_text(d / "spec.yaml", kSpec);
  const fs::path run = d / "run";
  ASSERT_EQ(run_runner(shell_quote((d / "spec.yaml").string()) + " --run-dir " + shell_quote(run.string())).status, 0);
  for (const char* file : {"metrics.jsonl", "log.txt"}) {
    const std::string good = read_text(run / file);
    for (const auto& s : specials()) {
      SCOPED_TRACE(std::string(file) + " as " + s.kind);
      replace_with(run / file, s);
      expect_refused(run_guarded("resume " + shell_quote(run.string()) + " --from trained"), 1, file, s.kind);
      fs::remove_all(run / file);
      write_text(run / file, good);
    }
  }
  // A symlink to a regular file outside the run: refused, and the file outside stays untouched.
  write_text(d / "outside.txt", "untouched\n");
  fs::remove(run / "metrics.jsonl");
  fs::create_symlink(d / "outside.txt", run / "metrics.jsonl");
  expect_refused(run_guarded("resume " + shell_quote(run.string()) + " --from trained"), 1, "metrics.jsonl",
                 "a symlink");
  EXPECT_EQ(read_text(d / "outside.txt"), "untouched\n");
}

TEST(HostileFiles, SummaryOrMetricsThatIsAFifoADeviceADirectoryOrALoopIsAnErrorOfRunnerReport) {
  for (const char* file : {"summary.json", "metrics.jsonl"}) {
    for (const auto& s : specials()) {
      SCOPED_TRACE(std::string(file) + " as " + s.kind);
      TempDir d;
      write_text(d / "run" / "summary.json", R"({"stages": {}})");
      write_text(d / "run" / "metrics.jsonl", "");
      replace_with(d / "run" / file, s);
      expect_refused(run_guarded("report --no-video " + shell_quote((d / "run").string())), 1, file, s.kind);
      EXPECT_FALSE(fs::exists(d / "run" / "report.md"));
    }
  }
}

// Files read whole are limited (il::kMaxRunFileBytes, il::kMaxMetricsBytes): an oversized one
// (sparse here: no disk is used) is refused by name before anything is read.
TEST(HostileFiles, OversizedRunFilesAreRefusedByName) {
  TempDir d;
  write_text(d / "spec.yaml", kSpec);
  const fs::path run = d / "run";
  ASSERT_EQ(run_runner(shell_quote((d / "spec.yaml").string()) + " --run-dir " + shell_quote(run.string())).status, 0);
  auto expect_over = [](const CommandResult& r, const std::string& file, std::uintmax_t limit) {
    EXPECT_EQ(r.status, 1) << r.output;
    EXPECT_TRUE(has(r.output, file + ": cannot read: ")) << r.output;
    EXPECT_TRUE(has(r.output, "more than the limit of " + std::to_string(limit) + " bytes")) << r.output;
  };
  const std::string good = read_text(run / "state.json");
  fs::resize_file(run / "state.json", il::kMaxRunFileBytes + 1);
  expect_over(run_guarded("resume " + shell_quote(run.string()) + " --from trained"), "state.json",
              il::kMaxRunFileBytes);
  write_text(run / "state.json", good);
  for (const auto& [file, limit] : {std::pair<const char*, std::uintmax_t>{"summary.json", il::kMaxRunFileBytes},
                                    {"metrics.jsonl", il::kMaxMetricsBytes}}) {
    SCOPED_TRACE(file);
    const std::string kept = read_text(run / file);
    fs::resize_file(run / file, limit + 1);
    expect_over(run_guarded("report --no-video " + shell_quote(run.string())), file, limit);
    write_text(run / file, kept);
  }
  EXPECT_EQ(run_runner("report --no-video " + shell_quote(run.string())).status, 0);
}

TEST(HostileFiles, EvalOutputOfStateJsonPointingOutsideTheRunIsAnErrorOfRunnerReport) {
  for (const char* eval : {"/etc/passwd", "../outside.json", "link/eval.json"}) {
    SCOPED_TRACE(eval);
    TempDir d;
    write_text(d / "outside.json", R"({"mean_reward": 1})");
    write_text(d / "run" / "summary.json",
               R"({"stages": {"ev": {"plugin": "evaluator", "status": "done", "mean_reward": 1}}})");
    write_text(d / "run" / "metrics.jsonl", "");
    write_text(d / "run" / "state.json", json{{"stages", {{"ev", {{"outputs", {{"eval", eval}}}}}}}}.dump());
    fs::create_directory_symlink(d.path, d / "run" / "link");
    write_text(d / "eval.json", R"({"mean_reward": 1})");
    auto r = run_guarded("report --no-video " + shell_quote((d / "run").string()));
    EXPECT_EQ(r.status, 1) << r.output;
    EXPECT_TRUE(has(r.output, "state.json: stage 'ev' output 'eval'")) << r.output;
    EXPECT_TRUE(has(r.output, "expected a relative path inside")) << r.output;
  }
}

TEST(HostileFiles, PolicyJsonThatIsAFifoADeviceADirectoryOrALoopIsAnErrorOfRunnerEvaluate) {
  for (const auto& s : specials()) {
    SCOPED_TRACE(s.kind);
    TempDir d;
    fs::create_directories(d / "ckpt");
    s.make(d / "ckpt" / "policy.json");
    expect_refused(run_guarded("evaluate --env point_mass --seeds 0:1 --policy " + shell_quote((d / "ckpt").string())),
                   1, "policy.json", s.kind);
    expect_error(error_of([&] { il::load_policy(d / "ckpt", registry()); }, d / "ckpt" / "policy.json"), "policy.json",
                 s.kind);
  }
}

TEST(HostileFiles, DatasetThatIsAFifoADeviceADirectoryOrALoopIsAnErrorNamingIt) {
  for (const auto& s : specials()) {
    SCOPED_TRACE(s.kind);
    TempDir d;
    s.make(d / "demos.h5");
    expect_error(error_of([&] { il::Dataset::load(d / "demos.h5"); }, d / "demos.h5"), "demos.h5", s.kind);
  }
}

TEST(HostileFiles, PluginLibraryThatIsAFifoADeviceADirectoryOrALoopIsReportedAndTheOthersListed) {
  for (const auto& s : specials()) {
    SCOPED_TRACE(s.kind);
    TempDir d;
    s.make(d / "libil_special.so");
    expect_error(error_of([&] { il::load_plugin_file(d / "libil_special.so"); }, d / "libil_special.so"),
                 "libil_special.so", s.kind);
    auto r = run_guarded("plugins --plugin-path " + shell_quote(d.path.string()));
    expect_refused(r, 1, "libil_special.so", s.kind);
    EXPECT_TRUE(has(r.output, "point_mass")) << r.output;  // the other plugins are still listed
    EXPECT_TRUE(has(r.output, "cem")) << r.output;
  }
}

// A stage-cache entry whose stage.json is not a regular file is ignored with a warning naming it;
// the stage runs again.
TEST(HostileFiles, CacheEntryThatIsAFifoADeviceADirectoryOrALoopIsIgnoredWithAWarning) {
  TempDir d;
  std::string spec = kSpec;
  spec.replace(spec.find("train: {plugin: cem,"), 20, "train: {plugin: cem, cache: true,");
  write_text(d / "spec.yaml", spec);
  const std::string cmd =
      shell_quote((d / "spec.yaml").string()) + " results_dir=" + shell_quote((d / "results").string()) + " --run-dir ";
  ASSERT_EQ(run_runner(cmd + shell_quote((d / "first").string())).status, 0);
  fs::path entry;
  for (const auto& e : fs::directory_iterator(d / "results" / ".cache")) entry = e.path();
  ASSERT_FALSE(entry.empty());
  int n = 0;
  for (const auto& s : specials()) {
    SCOPED_TRACE(s.kind);
    replace_with(entry / "stage.json", s);
    auto r = run_guarded(cmd + shell_quote((d / ("run" + std::to_string(n++))).string()));
    EXPECT_EQ(r.status, 0) << r.output;  // the stage runs again
    EXPECT_TRUE(has(r.output, "ignoring the malformed cache entry")) << r.output;
    EXPECT_TRUE(has(r.output, "stage.json") && has(r.output, std::string("it is ") + s.kind)) << r.output;
  }
}
