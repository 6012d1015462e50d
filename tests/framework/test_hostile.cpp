// Hostile and damaged input: every case gives a clear error naming what is wrong (or is ignored
// with a warning), an exit status below 128, no hang, and nothing written outside the run.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/file.h>
#include <unistd.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <thread>

#include "il/error.h"
#include "il/files.h"
#include "il/registry.h"
#include "il/spec.h"
#include "il_test/support.h"

namespace fs = std::filesystem;
using namespace il::test;
using nlohmann::json;

namespace {

const char* kSpec = R"(experiment: hostile
env: {plugin: point_mass, max_steps: 30}
stages: [train, trained]
train: {plugin: cem, iterations: 2, population: 6, episodes: 1}
trained: {plugin: evaluator, checkpoint: "@train/policy", seeds: "100:103"}
)";

std::vector<il::SpecError> spec_errors(const std::string& yaml, const std::vector<std::string>& overrides = {}) {
  try {
    il::parse_spec(yaml, "spec.yaml", overrides, registry());
  } catch (const il::SpecErrors& e) {
    return e.errors();
  }
  ADD_FAILURE() << "spec was accepted:\n" << yaml;
  return {};
}

std::string first_error(const std::string& yaml, const std::vector<std::string>& overrides = {}) {
  auto e = spec_errors(yaml, overrides);
  return e.empty() ? std::string() : std::string(e[0].what());
}

}  // namespace

TEST(Hostile, DuplicateKeyIsAnErrorNamingItsLine) {
  const std::string yaml = std::string(kSpec) + "train: {plugin: cem}\n";
  const std::string e = first_error(yaml);
  EXPECT_NE(e.find("spec.yaml:6:1"), std::string::npos) << e;
  EXPECT_NE(e.find("duplicate key 'train'"), std::string::npos) << e;
}

TEST(Hostile, DuplicateKeyInsideASectionIsAnError) {
  std::string yaml = kSpec;
  yaml.replace(yaml.find("iterations: 2"), 13, "iterations: 2, iterations: 3");
  EXPECT_NE(first_error(yaml).find("duplicate key 'iterations'"), std::string::npos);
}

TEST(Hostile, ExperimentNameWithANewlineOrNulIsAnError) {
  for (const std::string& bad : {std::string("\"a\\nb\""), std::string("\"a\\0b\""), std::string("\"../x\""),
                                 std::string("\".hidden\""), std::string("\"a b\"")}) {
    std::string yaml = kSpec;
    yaml.replace(0, std::string("experiment: hostile").size(), "experiment: " + bad);
    const std::string e = first_error(yaml);
    EXPECT_NE(e.find("expected a plain name"), std::string::npos) << bad;
    EXPECT_EQ(e.find('\n'), std::string::npos) << "control characters are shown escaped: " << e;
  }
}

TEST(Hostile, StageNameWithAPathSeparatorIsAnError) {
  std::string yaml = "experiment: x\nenv: {plugin: point_mass}\nstages: [\"../t\"]\n\"../t\": {plugin: cem}\n";
  EXPECT_NE(first_error(yaml).find("expected a stage name"), std::string::npos);
}

TEST(Hostile, OverrideWithANewlineIsRefusedAsYamlInjection) {
  const std::string e = first_error(kSpec, {"train.iterations=2\ntrained: {plugin: cem}"});
  EXPECT_NE(e.find("control characters"), std::string::npos) << e;
  EXPECT_NE(e.find("\\n"), std::string::npos) << "the newline is shown escaped: " << e;
}

TEST(Hostile, EmptyEvaluationSeedsAreAnErrorNotAMeanOfNothing) {
  std::string yaml = kSpec;
  yaml.replace(yaml.find("seeds: \"100:103\""), 16, "seeds: []");
  EXPECT_NE(first_error(yaml).find("at least one evaluation seed"), std::string::npos);
}

TEST(Hostile, NulInANameNeverHangsTheRunner) {
  TempDir d;
  write_text(d / "spec.yaml", std::string(kSpec).replace(0, 19, "experiment: \"a\\0b\""));
  auto r = run_command("timeout 20 " + shell_quote(runner()) + " " + shell_quote((d / "spec.yaml").string()) +
                       " results_dir=" + shell_quote((d / "results").string()));
  EXPECT_EQ(r.status, 2) << r.output;  // a spec error, not the timeout's 124
  EXPECT_FALSE(fs::exists(d / "results"));
}

TEST(Hostile, TruncatedPluginLibraryIsReportedByNameWithoutACrash) {
  TempDir d;
  const std::string lib = read_text(plugin_dir() / "libil_point_mass.so");
  for (std::size_t keep : {std::size_t{40}, lib.size() / 2, lib.size() - 100}) {
    write_text(d / "libil_trunc.so", lib.substr(0, keep));
    try {
      il::load_plugin_file(d / "libil_trunc.so");
      ADD_FAILURE() << "a library truncated to " << keep << " bytes was loaded";
    } catch (const il::Error& e) {
      EXPECT_NE(std::string(e.what()).find("libil_trunc.so"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("truncated"), std::string::npos) << e.what();
    }
    auto r = run_runner("plugins --plugin-path " + shell_quote(d.path.string()));
    EXPECT_EQ(r.status, 1) << "exit " << r.status << " with " << keep << " bytes: " << r.output;
    EXPECT_NE(r.output.find("libil_trunc.so"), std::string::npos) << r.output;
  }
}

TEST(Hostile, ForeignFileWithAnElfMagicIsAClearError) {
  TempDir d;
  write_text(d / "libil_fake.so", std::string("\x7f"
                                              "ELF") +
                                      std::string(60, '\x01'));
  try {
    il::load_plugin_file(d / "libil_fake.so");
    ADD_FAILURE() << "a fake ELF file was loaded";
  } catch (const il::Error& e) {
    EXPECT_NE(std::string(e.what()).find("libil_fake.so"), std::string::npos) << e.what();
  }
}

TEST(Hostile, CrashedStageMessageCarriesNoLibraryStackTrace) {
  struct Traced : std::exception {
    const char* what() const noexcept override {
      return "shape mismatch\nException raised from check at /x/y.cpp:12 (most recent call first):\nframe #0: f()";
    }
  };
  EXPECT_EQ(il::error_message(Traced{}), "shape mismatch");
}

TEST(Hostile, ManySimultaneousRunsWithTheSameSeedNeverShareADirectory) {
  TempDir d;
  write_text(d / "spec.yaml", kSpec);
  const std::string cmd = shell_quote(runner()) + " " + shell_quote((d / "spec.yaml").string()) +
                          " results_dir=" + shell_quote((d / "results").string());
  constexpr int kRuns = 6;
  std::vector<std::thread> ts;
  std::vector<CommandResult> rs(kRuns);
  for (int i = 0; i < kRuns; ++i) ts.emplace_back([&, i] { rs[i] = run_command(cmd); });
  for (auto& t : ts) t.join();
  std::set<fs::path> dirs;
  for (const auto& e : fs::directory_iterator(d / "results" / "hostile")) dirs.insert(e.path());
  for (const auto& r : rs) EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_EQ(dirs.size(), static_cast<std::size_t>(kRuns));
  // Each directory holds exactly one run's records (a shared one would hold the records twice).
  for (const auto& dir : dirs) {
    std::ifstream in(dir / "metrics.jsonl");
    int evals = 0;
    for (std::string line; std::getline(in, line);) evals += json::parse(line)["stage"] == "trained";
    EXPECT_EQ(evals, 1) << dir;
  }
}

TEST(Hostile, ResumeOfARunThatIsStillRunningIsRefused) {
  TempDir d;
  write_text(d / "spec.yaml", kSpec);
  ASSERT_EQ(
      run_runner(shell_quote((d / "spec.yaml").string()) + " --run-dir " + shell_quote((d / "run").string())).status,
      0);
  // Hold the run's lock as a running runner would.
  const int fd = ::open((d / "run" / ".lock").c_str(), O_RDWR);
  ASSERT_GE(fd, 0);
  ASSERT_EQ(::flock(fd, LOCK_EX | LOCK_NB), 0);
  auto r = run_runner("resume " + shell_quote((d / "run").string()) + " --from train");
  ::close(fd);
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_NE(r.output.find("another runner process"), std::string::npos) << r.output;
  EXPECT_EQ(run_runner("resume " + shell_quote((d / "run").string()) + " --from train").status, 0);
}

TEST(Hostile, EditedSpecYamlOfAFinishedRunIsNotResumed) {
  TempDir d;
  write_text(d / "spec.yaml", kSpec);
  const fs::path run = d / "run";
  ASSERT_EQ(run_runner(shell_quote((d / "spec.yaml").string()) + " --run-dir " + shell_quote(run.string())).status, 0);
  std::string s = read_text(run / "spec.yaml");
  const auto p = s.find("iterations: 2");
  ASSERT_NE(p, std::string::npos) << s;
  write_text(run / "spec.yaml", s.replace(p, 13, "iterations: 9"));
  auto r = run_runner("resume " + shell_quote(run.string()) + " --from trained");
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_NE(r.output.find("edited after the run started"), std::string::npos) << r.output;
}

TEST(Hostile, CraftedCacheEntryPointingOutsideItsFolderIsIgnoredAndDeletesNothing) {
  TempDir d;
  std::string spec = kSpec;
  spec.replace(spec.find("train: {plugin: cem,"), 20, "train: {plugin: cem, cache: true,");
  write_text(d / "spec.yaml", spec);
  const std::string cmd =
      shell_quote((d / "spec.yaml").string()) + " results_dir=" + shell_quote((d / "results").string()) + " --run-dir ";
  ASSERT_EQ(run_runner(cmd + shell_quote((d / "a").string())).status, 0);
  // Point the cached entry's output at a folder outside results/.
  fs::path entry;
  for (const auto& e : fs::directory_iterator(d / "results" / ".cache")) entry = e.path();
  ASSERT_FALSE(entry.empty());
  write_text(d / "victim" / "keep.txt", "precious");
  json st = json::parse(read_text(entry / "stage.json"));
  st["outputs"]["policy"] = "../../../victim";
  write_text(entry / "stage.json", st.dump());
  auto r = run_runner(cmd + shell_quote((d / "b").string()));
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("ignoring the malformed cache entry"), std::string::npos) << r.output;
  EXPECT_EQ(read_text(d / "victim" / "keep.txt"), "precious");
  // And plain garbage in stage.json is ignored the same way.
  write_text(entry / "stage.json", "{not json");
  EXPECT_EQ(run_runner(cmd + shell_quote((d / "c").string())).status, 0);
}

TEST(Hostile, PluginPathBeforeTheCommandDoesNotChangeWhichCommandRuns) {
  TempDir d;
  write_text(d / "spec.yaml", kSpec);
  auto r = run_command("cd " + shell_quote(d.path.string()) + " && " + shell_quote(runner()) + " --plugin-path " +
                       shell_quote(plugin_dir().string()) + " validate spec.yaml");
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_FALSE(fs::exists(d / "results")) << "validate ran the experiment:\n" << r.output;
}

TEST(Hostile, PluginPathTakesOneDirectoryAndLeavesTheOverridesAlone) {
  TempDir d;
  write_text(d / "spec.yaml", kSpec);
  // The override after the directory must reach the spec (here: a bad value, so validation fails on it).
  auto r = run_runner("validate --plugin-path " + shell_quote(plugin_dir().string()) + " " +
                      shell_quote((d / "spec.yaml").string()) + " train.iterations=x");
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("train.iterations=x"), std::string::npos) << r.output;
}

TEST(Hostile, MissingPluginPathDirectoryIsAnError) {
  TempDir d;
  write_text(d / "spec.yaml", kSpec);
  auto r = run_runner("validate --plugin-path " + shell_quote((d / "nope").string()) + " " +
                      shell_quote((d / "spec.yaml").string()));
  EXPECT_NE(r.status, 0) << r.output;
  EXPECT_LT(r.status, 128) << r.output;
  EXPECT_NE(r.output.find("nope"), std::string::npos) << r.output;
}
