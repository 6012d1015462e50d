// The runner's command line: one command table, and the shared option (--plugin-path) declared once:
// it may stand before or after the command's name, takes one directory per occurrence, never
// changes which command runs or swallows the arguments after it, and a missing directory is named.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "il/files.h"
#include "il_test/support.h"

namespace fs = std::filesystem;
using namespace il::test;

namespace {

const char* kSpec = R"(experiment: cli
env: {plugin: point_mass, max_steps: 30}
stages: [train, trained]
train: {plugin: cem, iterations: 2, population: 6, episodes: 1}
trained: {plugin: evaluator, checkpoint: "@train/policy", seeds: "100:103"}
)";

const std::vector<std::string> kCommands = {"run",   "validate", "plugins", "resume", "evaluate",
                                            "trace", "bench",    "report",  "sweep",  "export-dataset"};

// `runner ARGS` run in `dir` (so a run that should not happen would write dir/results).
CommandResult runner_in(const fs::path& dir, const std::string& args) {
  return run_command("cd " + shell_quote(dir.string()) + " && " + shell_quote(runner()) + " " + args);
}

std::string pp() { return shell_quote(plugin_dir().string()); }

}  // namespace

TEST(RunnerCli, LeadingPluginPathThenASpecRunsItAndKeyValueIsAnOverride) {
  TempDir d;
  write_text(d / "spec.yaml", kSpec);
  for (const std::string& opt : {"--plugin-path " + pp(), "--plugin-path=" + pp()}) {
    // A bad override value: if k=v reached the spec it fails validation naming it, and nothing runs.
    auto r = runner_in(d.path, opt + " spec.yaml train.iterations=x");
    EXPECT_EQ(r.status, 2) << opt << "\n" << r.output;
    EXPECT_NE(r.output.find("train.iterations=x"), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(d / "results")) << r.output;
  }
  // And with a good one the implicit `run` runs the experiment with it.
  auto r = runner_in(d.path, "--plugin-path " + pp() + " spec.yaml train.iterations=1");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_TRUE(fs::exists(d / "results" / "cli")) << r.output;
}

TEST(RunnerCli, PluginPathBetweenTheArgumentsOfACommandTakesOneValue) {
  TempDir d;
  write_text(d / "spec.yaml", kSpec);
  auto r = runner_in(d.path, "validate spec.yaml --plugin-path " + pp() + " train.iterations=x");
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("train.iterations=x"), std::string::npos) << r.output;
  r = runner_in(d.path, "--plugin-path " + pp() + " validate --plugin-path " + pp() + " spec.yaml");
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("spec.yaml: OK"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(d / "results")) << "validate ran the experiment:\n" << r.output;
}

TEST(RunnerCli, MissingPluginPathDirectoryIsAnErrorNamingItWhereverItStands) {
  TempDir d;
  write_text(d / "spec.yaml", kSpec);
  const std::string missing = shell_quote((d / "no_such_dir").string());
  for (const std::string& args :
       {"--plugin-path " + missing + " spec.yaml", "--plugin-path " + missing + " validate spec.yaml",
        "validate spec.yaml --plugin-path " + missing, "plugins --plugin-path=" + missing}) {
    auto r = runner_in(d.path, args);
    EXPECT_NE(r.status, 0) << args << "\n" << r.output;
    EXPECT_LT(r.status, 128) << r.output;
    EXPECT_NE(r.output.find("no_such_dir"), std::string::npos) << args << "\n" << r.output;
    EXPECT_FALSE(fs::exists(d / "results")) << args << "\n" << r.output;
  }
}

TEST(RunnerCli, EveryCommandIsListedOnceAndTakesTheSharedOption) {
  auto help = run_runner("--help");
  ASSERT_EQ(help.status, 0) << help.output;
  EXPECT_NE(help.output.find("--plugin-path"), std::string::npos) << help.output;
  for (const auto& c : kCommands) {
    const std::string line = "\n  " + c + " ";
    const auto at = help.output.find(line);
    EXPECT_NE(at, std::string::npos) << c << " missing from\n" << help.output;
    EXPECT_EQ(help.output.find(line, at + 1), std::string::npos) << c << " listed twice";
    auto r = run_runner(c + " --plugin-path " + pp() + " --help");
    EXPECT_EQ(r.status, 0) << c << ": " << r.output;
  }
}

TEST(RunnerCli, PluginPathReachesTheCommandBeforeOrAfterItsName) {
  TempDir d;
  fs::create_directories(d / "extra");
  const std::string extra = shell_quote((d / "extra").string());
  for (const std::string& args : {"--plugin-path " + extra + " plugins", "plugins --plugin-path " + extra}) {
    auto r = run_runner(args);
    EXPECT_EQ(r.status, 0) << args << "\n" << r.output;
    EXPECT_NE(r.output.find("search path: " + (d / "extra").string()), std::string::npos) << args << "\n" << r.output;
  }
  // The sweep hands it on to every trial.
  write_text(d / "spec.yaml", kSpec);
  auto r = runner_in(d.path, "--plugin-path " + extra + " sweep spec.yaml train.iterations=1,2 --dry-run");
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("--plugin-path " + (d / "extra").string()), std::string::npos) << r.output;
}

namespace {

nlohmann::json bench_json(const std::string& args) {
  auto r = run_runner("bench point_mass --envs 1 --threads 1 --steps 200 --resets 4 " + args);
  EXPECT_EQ(r.status, 0) << args << "\n" << r.output;
  const auto brace = r.output.find('{');
  if (brace == std::string::npos) return {};
  return nlohmann::json::parse(r.output.substr(brace, r.output.find('\n', brace) - brace));
}

}  // namespace

// `runner bench --actions`: named workloads and a file; the framework knows no env's driving (an
// env declares it: Env::typical_action_box); point_mass declares none.
TEST(RunnerCli, BenchActionsAreUniformDriveOrAFile) {
  auto u = bench_json("--actions uniform");
  EXPECT_EQ(u["actions"], "uniform");
  EXPECT_EQ(u["action_source"], "the action space");
  EXPECT_GT(u["step_time_us"]["total"].get<double>(), 0);
  EXPECT_EQ(u["step_time_us"].size(), 1u) << u;  // point_mass measures no phases: the total only
  auto d = bench_json("");                       // drive is the default
  EXPECT_EQ(d["actions"], "drive");
  EXPECT_NE(d["action_source"].get<std::string>().find("declares no typical_action_box"), std::string::npos) << d;
  TempDir t;
  write_text(t / "actions.txt", "# steer the mass right, then up\n1 0\n0.5, 1\n");
  auto f = bench_json("--actions " + shell_quote((t / "actions.txt").string()));
  EXPECT_NE(f["action_source"].get<std::string>().find("(2 actions)"), std::string::npos) << f;
  write_text(t / "actions.json", "[[1, 0], [0, 1], [-1, -1]]");
  auto j = bench_json("--actions " + shell_quote((t / "actions.json").string()));
  EXPECT_NE(j["action_source"].get<std::string>().find("(3 actions)"), std::string::npos) << j;
}

TEST(RunnerCli, BenchActionFileErrorsNameTheFileAndTheAction) {
  TempDir t;
  write_text(t / "short.txt", "1 0\n1\n");
  auto r = run_runner("bench point_mass --actions " + shell_quote((t / "short.txt").string()));
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_NE(r.output.find("short.txt: action 1"), std::string::npos) << r.output;
  write_text(t / "word.txt", "1 zero\n");
  r = run_runner("bench point_mass --actions " + shell_quote((t / "word.txt").string()));
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_NE(r.output.find("word.txt:1: 'zero' is not a number"), std::string::npos) << r.output;
  r = run_runner("bench point_mass --actions " + shell_quote((t / "none.txt").string()));
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_NE(r.output.find("expected drive, uniform or a file of actions"), std::string::npos) << r.output;
}

// The BLAS kernels are pinned (framework/runner/blas_kernels.h): with OPENBLAS_CORETYPE unset the
// run computes with OpenBLAS's Haswell kernels and says so in run.json; a value the environment
// sets is kept, and recorded as given.
TEST(RunnerCli, PinsOpenBlasToHaswellUnlessTheEnvironmentSetsTheCoreType) {
#if defined(__x86_64__)
  if (!__builtin_cpu_supports("avx2") || !__builtin_cpu_supports("fma")) GTEST_SKIP() << "no AVX2 + FMA";
#else
  GTEST_SKIP() << "not x86-64";
#endif
  TempDir d;
  write_text(d / "spec.yaml", kSpec);
  auto coretype = [&](const std::string& env, const std::string& name) {
    auto r = run_command("cd " + shell_quote(d.path.string()) + " && env " + env + " " + shell_quote(runner()) +
                         " --plugin-path " + pp() + " spec.yaml train.iterations=1 --run-dir " + name);
    EXPECT_EQ(r.status, 0) << r.output;
    auto j = nlohmann::json::parse(il::read_file(d / name / "run.json"));
    return j.at("blas").at("OPENBLAS_CORETYPE");
  };
  EXPECT_EQ(coretype("-u OPENBLAS_CORETYPE", "unset"), "Haswell");
  EXPECT_EQ(coretype("OPENBLAS_CORETYPE=Zen", "given"), "Zen");
  EXPECT_EQ(coretype("OPENBLAS_CORETYPE=", "empty"), "");
}
