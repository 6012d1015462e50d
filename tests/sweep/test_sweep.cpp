// Sweeps: expansion (grid, ranges, random draws, seeds, command line), the manifest and resume of a
// killed sweep, failure isolation, --trial K, the Slurm script, real local sweeps on point_mass and
// a real single-node Slurm cluster when one can be started on localhost.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <set>
#include <thread>

#include "il/error.h"
#include "il/files.h"
#include "il/registry.h"
#include "il/sweep.h"
#include "il_test/support.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

using il::test::run_command;
using il::test::TempDir;

const std::string kBase = (il::test::source_dir() / "configs/point_mass.yaml").string();
const std::string kRunner = il::test::runner();
// Small trials: 10 evaluation episodes, few CEM iterations.
const std::string kFast =
    "overrides: [eval_expert.seeds=\"1000:1004\", eval_trained.seeds=\"1000:1004\", train.population=8, "
    "train.episodes=1]\nobjective: stages.eval_trained.mean_reward\n";

il::SweepSpec parse(const std::string& yaml, const std::vector<std::string>& args = {}) {
  return il::parse_sweep_spec("base: " + kBase + "\n" + yaml, "test_sweep.yaml", fs::current_path(), args);
}

std::vector<std::string> all_overrides(const il::SweepSpec& s) {
  std::vector<std::string> v;
  for (const auto& t : s.trials) {
    std::string x;
    for (const auto& o : t.overrides) x += (x.empty() ? "" : " ") + o;
    v.push_back(x);
  }
  return v;
}

std::string write_spec(const fs::path& dir, const std::string& name, const std::string& body) {
  fs::path p = dir / name;
  std::ofstream(p) << "base: " << kBase << "\n" << body;
  return p.string();
}

// Seeds as a range string, scalar sweep values and a fixed override.
constexpr const char* kSeedRangeAndScalars =
    "overrides: [train.episodes=2]\nsweep:\n  train.population: 16\n  eval_trained.seeds: \"1000:1010\"\nseeds: "
    "\"3:6\"\n";

// samples: seeded draws that are fixed for the sweep (same seed -> same values); after a random_seed.
constexpr const char* kRangeSamples = "sweep:\n  x: {range: [0.1, 1.0], samples: 4}\n";

// A random-mode sweep with the given random_seed.
il::SweepSpec random_mode(int random_seed) {
  return parse("random_seed: " + std::to_string(random_seed) +
               "\nmode: random\nsamples: 5\nsweep:\n  lr: {loguniform: [0.0001, 0.1]}\n  n: {randint: [1, 4]}\n"
               "  act: [relu, tanh]\nseeds: [0, 1]\n");
}

// The message of the error that parsing `yaml` throws, or "(no error)".
std::string error_of(const std::string& yaml) {
  try {
    parse(yaml);
  } catch (const il::Error& e) {
    return std::string(e.what());
  }
  return std::string("(no error)");
}

// A Hydra-style command line sweep of an experiment spec (no sweep file).
il::SweepSpec multirun() {
  return il::parse_sweep_spec(
      "experiment: x\n", "configs/dagger.yaml", fs::current_path(),
      {"bc.epochs=5,10,20", "seed=0,1,2", "train.iterations=3", "a.b=range(1,4)", "c=choice(x,'y,z')", "d=[1,2]"});
}

// A sweep with every Slurm launcher option set.
constexpr const char* kFullSlurmLauncher =
    "sweep:\n  train.iterations: [2, 3]\nseeds: [0, 1]\nthreads: 2\n"
    "launcher: {name: slurm, cpus: 4, mem: 2G, time: \"00:30:00\", partition: debug, account: lab, max_parallel: 3,"
    " setup: [\"module load gcc\"], sbatch_args: [\"--exclusive\"]}\n";

// Options for a Slurm script of a sweep in `sweep_dir`, run by an installed runner.
il::SweepOptions slurm_options(const fs::path& sweep_dir) {
  il::SweepOptions opt;
  opt.runner = "/opt/il/bin/runner";
  opt.sweep_dir = sweep_dir;
  opt.plugin_dirs = {"/opt/il/plugins"};
  return opt;
}

json manifest(const fs::path& dir) { return il::read_manifest(dir); }

int count_status(const json& m, const std::string& status) {
  int n = 0;
  for (const auto& t : m["trials"]) n += t["status"] == status;
  return n;
}

}  // namespace

// --- expansion --------------------------------------------------------------------------------

TEST(SweepExpand, GridIsTheCrossProductWithSeedsInnermost) {
  auto s = parse("sweep:\n  train.iterations: [5, 10]\n  train.init_std: {values: [0.1, 0.5, 1.0]}\nseeds: [0, 1]\n");
  ASSERT_EQ(s.trials.size(), 12u);
  auto v = all_overrides(s);
  EXPECT_EQ(v[0], "train.iterations=5 train.init_std=0.1 seed=0");
  EXPECT_EQ(v[1], "train.iterations=5 train.init_std=0.1 seed=1");
  EXPECT_EQ(v[2], "train.iterations=5 train.init_std=0.5 seed=0");
  EXPECT_EQ(v[11], "train.iterations=10 train.init_std=1.0 seed=1");
  for (std::size_t i = 0; i < s.trials.size(); ++i) EXPECT_EQ(s.trials[i].index, static_cast<int>(i));
  EXPECT_EQ(s.trials[3].params.at("train.init_std"), "0.5");
  EXPECT_EQ(s.trials[3].params.at("seed"), "1");
  EXPECT_EQ(s.swept_keys(), (std::vector<std::string>{"train.iterations", "train.init_std", "seed"}));
}

TEST(SweepExpand, SeedRangeGivesOneTrialPerSeed) {
  auto s = parse(kSeedRangeAndScalars);
  ASSERT_EQ(s.trials.size(), 3u);
  EXPECT_EQ(all_overrides(s), (std::vector<std::string>{"seed=3", "seed=4", "seed=5"}));
}

TEST(SweepExpand, ScalarSweepValuesJoinTheFixedOverrides) {
  auto s = parse(kSeedRangeAndScalars);
  EXPECT_EQ(s.fixed,
            (std::vector<std::string>{"train.episodes=2", "train.population=16", "eval_trained.seeds=\"1000:1010\""}));
}

TEST(SweepExpand, NoDimensionGivesOneTrialOfTheBaseSpec) {
  auto none = parse("objective: stages.train.best_return\n");
  ASSERT_EQ(none.trials.size(), 1u);
  EXPECT_TRUE(none.trials[0].overrides.empty());
}

TEST(SweepExpand, NumStepAndLogRangesIncludeBothEnds) {
  auto s = parse(
      "sweep:\n  a.lin: {range: [0.0, 1.0], num: 3}\n  a.int: {range: [1, 9], step: 4}\n"
      "  a.log: {range: [0.001, 0.1], num: 3, log: true}\n");
  EXPECT_EQ(s.dims[0].values, (std::vector<std::string>{"0.0", "0.5", "1.0"}));
  EXPECT_EQ(s.dims[1].values, (std::vector<std::string>{"1", "5", "9"}));
  ASSERT_EQ(s.dims[2].values.size(), 3u);
  EXPECT_NEAR(std::stod(s.dims[2].values[1]), 0.01, 1e-12);
  EXPECT_EQ(s.trials.size(), 27u);
}

TEST(SweepExpand, RangeSamplesAreDrawnWithinTheRange) {
  auto a = parse(std::string("random_seed: 7\n") + kRangeSamples);
  ASSERT_EQ(a.dims[0].values.size(), 4u);
  for (const auto& v : a.dims[0].values) {
    EXPECT_GE(std::stod(v), 0.1);
    EXPECT_LE(std::stod(v), 1.0);
  }
}

TEST(SweepExpand, RangeSamplesDependOnTheRandomSeedNotOnOtherDimensions) {
  auto a = parse(std::string("random_seed: 7\n") + kRangeSamples);
  auto b = parse(std::string("random_seed: 7\n") + kRangeSamples + "  y: [1, 2]\n");
  ASSERT_EQ(a.dims[0].values.size(), 4u);
  EXPECT_EQ(a.dims[0].values, b.dims[0].values);  // another dimension does not change them
  auto c = parse(std::string("random_seed: 8\n") + kRangeSamples);
  EXPECT_NE(a.dims[0].values, c.dims[0].values);
}

TEST(SweepExpand, RandomDrawsAreSeeded) {
  auto a = random_mode(1), b = random_mode(1), c = random_mode(2);
  EXPECT_EQ(all_overrides(a), all_overrides(b));
  EXPECT_NE(all_overrides(a), all_overrides(c));
}

TEST(SweepExpand, RandomDrawsStayWithinTheirDistributions) {
  auto a = random_mode(1);
  ASSERT_EQ(a.trials.size(), 10u);  // 5 draws x 2 seeds
  for (const auto& t : a.trials) {
    double lr = std::stod(t.params.at("lr"));
    EXPECT_GE(lr, 0.0001);
    EXPECT_LE(lr, 0.1);
    int64_t n = std::stoll(t.params.at("n"));
    EXPECT_GE(n, 1);
    EXPECT_LE(n, 4);
    EXPECT_TRUE(t.params.at("act") == "relu" || t.params.at("act") == "tanh");
  }
}

TEST(SweepExpand, RandomModeRunsEachDrawWithEverySeed) {
  auto a = random_mode(1);
  ASSERT_EQ(a.trials.size(), 10u);  // 5 draws x 2 seeds
  std::set<std::string> lrs;
  for (const auto& t : a.trials) lrs.insert(t.params.at("lr"));
  EXPECT_EQ(lrs.size(), 5u);
  EXPECT_EQ(a.trials[0].params.at("lr"), a.trials[1].params.at("lr"));  // one draw, both seeds
  EXPECT_EQ(a.trials[0].params.at("seed"), "0");
  EXPECT_EQ(a.trials[1].params.at("seed"), "1");
}

TEST(SweepExpand, CommandLineSweepOfAnExperimentSpecUsesItAsTheBase) {
  EXPECT_EQ(multirun().base, fs::absolute("configs/dagger.yaml").lexically_normal());
}

TEST(SweepExpand, CommandLineValueListsRangesAndChoicesAreDimensions) {
  auto s = multirun();
  ASSERT_EQ(s.dims.size(), 3u);
  EXPECT_EQ(s.dims[0].values, (std::vector<std::string>{"5", "10", "20"}));
  EXPECT_EQ(s.dims[1].values, (std::vector<std::string>{"1", "2", "3"}));  // Hydra's range: stop excluded
  EXPECT_EQ(s.dims[2].values, (std::vector<std::string>{"x", "'y,z'"}));
}

TEST(SweepExpand, CommandLineSeedListGivesTheSeeds) { EXPECT_EQ(multirun().seeds, (std::vector<int64_t>{0, 1, 2})); }

TEST(SweepExpand, CommandLineSingleValuesAndListLiteralsAreFixedOverrides) {
  EXPECT_EQ(multirun().fixed, (std::vector<std::string>{"train.iterations=3", "d=[1,2]"}));
}

TEST(SweepExpand, CommandLineTrialsAreTheCrossProductOfDimensionsAndSeeds) {
  EXPECT_EQ(multirun().trials.size(), 3u * 3 * 2 * 3);
}

// the command line replaces a dimension of the file
TEST(SweepExpand, CommandLineReplacesADimensionOfTheFile) {
  auto t = parse("sweep:\n  train.iterations: [1, 2, 3]\n", {"train.iterations=7,8"});
  EXPECT_EQ(t.trials.size(), 2u);
  auto u = parse("sweep:\n  train.iterations: [1, 2, 3]\n", {"train.iterations=7"});
  EXPECT_EQ(u.trials.size(), 1u);
}

TEST(SweepExpand, SplitSweepValuesKeepsBracketsBracesAndQuotesTogether) {
  EXPECT_EQ(il::split_sweep_values("1,[2,3],\"a,b\",{x: 1, y: 2}"),
            (std::vector<std::string>{"1", "[2,3]", "\"a,b\"", "{x: 1, y: 2}"}));
}

TEST(SweepExpand, RangeWithoutACountIsAnErrorPointingToRandomMode) {
  EXPECT_NE(error_of("sweep:\n  x: {range: [0, 1]}\n").find("mode: random"), std::string::npos);
}

TEST(SweepExpand, MisspelledTopLevelKeySuggestsTheClosest) {
  EXPECT_NE(error_of("seds: [0, 1]\n").find("did you mean 'seeds'"), std::string::npos);
}

TEST(SweepExpand, EmptyRangeIsAnError) {
  EXPECT_NE(error_of("sweep:\n  x: {range: [1, 0], num: 2}\n").find("empty range"), std::string::npos);
}

TEST(SweepExpand, UnknownKeyOfADimensionIsAnError) {
  EXPECT_NE(error_of("sweep:\n  x: {rang: [1, 2]}\n").find("unknown key 'rang'"), std::string::npos);
}

TEST(SweepExpand, RandomModeWithoutSamplesIsAnError) {
  EXPECT_NE(error_of("mode: random\n").find("samples"), std::string::npos);
}

TEST(SweepExpand, NonNumericSeedIsAnError) { EXPECT_NE(error_of("seeds: [a]\n").find("seed"), std::string::npos); }

TEST(SweepExpand, UnknownDirectionIsAnError) {
  EXPECT_NE(error_of("direction: up\n").find("direction"), std::string::npos);
}

TEST(SweepExpand, ExampleSweepSpecsExpandToTrialsOfAnExistingBase) {
  for (const char* f : {"point_mass_sweep.yaml", "dagger_seeds.yaml", "point_mass_random.yaml"}) {
    fs::path p = il::test::source_dir() / "experiments" / f;
    auto s = il::load_sweep_spec(p, {});
    EXPECT_FALSE(s.trials.empty()) << f;
    EXPECT_TRUE(fs::exists(s.base)) << f << ": " << s.base;
  }
}

// --- the Slurm script ---------------------------------------------------------------------------

TEST(SweepSlurm, ArrayRangesSortTheIndicesAndJoinConsecutiveOnes) {
  EXPECT_EQ(il::slurm_array_ranges({0, 1, 2, 3}), "0-3");
  EXPECT_EQ(il::slurm_array_ranges({5, 0, 1, 3, 9, 10}), "0-1,3,5,9-10");
  EXPECT_EQ(il::slurm_array_ranges({4}), "4");
}

TEST(SweepSlurm, ScriptCarriesEveryLauncherOption) {
  TempDir tmp;
  il::SweepOptions opt = slurm_options(tmp.path / "sw");
  il::Sweep sw = il::prepare_sweep(parse(kFullSlurmLauncher), il::test::registry(), opt);
  std::string s = il::slurm_script(sw, {0, 1, 3}, opt);
  EXPECT_EQ(s.rfind("#!/bin/bash\n", 0), 0u) << s;
  for (const std::string line : {"#SBATCH --array=0-1,3%3\n", "#SBATCH --cpus-per-task=4\n", "#SBATCH --mem=2G\n",
                                 "#SBATCH --time=00:30:00\n", "#SBATCH --partition=debug\n", "#SBATCH --account=lab\n",
                                 "#SBATCH --exclusive\n", "module load gcc\n", "#SBATCH --job-name=sweep-test_sweep\n"})
    EXPECT_NE(s.find(line), std::string::npos) << line << " not in\n" << s;
  EXPECT_NE(s.find("#SBATCH --output=" + (sw.dir / "slurm").string() + "/%A_%a.out\n"), std::string::npos) << s;
  EXPECT_NE(s.find("exec /opt/il/bin/runner sweep " + sw.dir.string() +
                   " --trial \"$SLURM_ARRAY_TASK_ID\" --plugin-path /opt/il/plugins\n"),
            std::string::npos)
      << s;
}

// A newline in any value written into the script would start a shell line of its own.
TEST(SweepSlurm, ControlCharacterInALauncherOptionIsRefused) {
  TempDir tmp;
  il::SweepOptions opt = slurm_options(tmp.path / "sw");
  for (const std::string& launcher :
       {std::string("{name: slurm, job_name: \"x\\ntouch /tmp/pwned\"}"),
        std::string("{name: slurm, partition: \"a\\rb\"}"), std::string("{name: slurm, setup: [\"ok\\nrm -rf ~\"]}")}) {
    il::Sweep sw = il::prepare_sweep(parse("sweep:\n  train.iterations: [2]\nlauncher: " + launcher + "\n"),
                                     il::test::registry(), opt);
    try {
      il::slurm_script(sw, {0}, opt);
      ADD_FAILURE() << "script written for " << launcher;
    } catch (const il::Error& e) {
      EXPECT_NE(std::string(e.what()).find("control character"), std::string::npos) << e.what();
    }
  }
}

TEST(SweepSlurm, ScriptPutsEverySbatchLineBeforeTheFirstCommand) {
  TempDir tmp;
  il::SweepOptions opt = slurm_options(tmp.path / "sw");
  il::Sweep sw = il::prepare_sweep(parse(kFullSlurmLauncher), il::test::registry(), opt);
  std::string s = il::slurm_script(sw, {0, 1, 3}, opt);
  EXPECT_LT(s.rfind("#SBATCH"), s.find("set -euo pipefail"));
}

// resources default to the trial threads; the throttle from --parallel
TEST(SweepSlurm, ScriptDefaultsCpusToTheTrialThreadsAndThrottlesByParallel) {
  TempDir tmp;
  auto plain = parse("sweep:\n  train.iterations: [2, 3]\nthreads: 2\nlauncher: slurm\n");
  il::SweepOptions opt = slurm_options(tmp.path / "sw2");
  opt.parallel = 1;
  il::Sweep sw2 = il::prepare_sweep(plain, il::test::registry(), opt);
  std::string s2 = il::slurm_script(sw2, {0, 1}, opt);
  EXPECT_NE(s2.find("#SBATCH --cpus-per-task=2\n"), std::string::npos) << s2;
  EXPECT_NE(s2.find("#SBATCH --array=0-1%1\n"), std::string::npos) << s2;
  EXPECT_EQ(s2.find("--partition"), std::string::npos);
}

TEST(SweepSlurm, DryRunPrintsTheScriptAndSubmitsNothing) {
  TempDir tmp;
  std::string spec =
      write_spec(tmp.path, "s.yaml",
                 kFast + "sweep:\n  train.iterations: [2, 3]\nseeds: [0, 1, 2]\nlauncher: {name: slurm, mem: 1G}\n");
  fs::path dir = tmp.path / "sweep";
  // sbatch that fails loudly if it is ever called
  auto r = run_command("PATH=/nonexistent " + kRunner + " sweep " + spec + " --dry-run --sweep-dir " + dir.string());
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("#SBATCH --array=0-5\n"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("#SBATCH --mem=1G\n"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find(" sweep " + dir.string() + " --trial \"$SLURM_ARRAY_TASK_ID\""), std::string::npos)
      << r.output;
  EXPECT_FALSE(fs::exists(dir / "sweep.sbatch"));
}

// --launcher on the command line picks the launcher
TEST(SweepSlurm, LauncherOptionOnTheCommandLineSelectsSlurm) {
  TempDir tmp;
  std::string local = write_spec(tmp.path, "l.yaml", kFast + "sweep:\n  train.iterations: [2, 3]\n");
  fs::path dir = tmp.path / "sweep";
  auto r = run_command(kRunner + " sweep " + local + " --launcher slurm --dry-run --sweep-dir " + dir.string());
  EXPECT_NE(r.output.find("#SBATCH --array=0-1\n"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir / "trial_0"));
}

TEST(SweepSlurm, MissingSbatchIsAClearError) {
  TempDir tmp;
  std::string spec =
      write_spec(tmp.path, "s.yaml",
                 kFast + "sweep:\n  train.iterations: [2]\nlauncher: {name: slurm, sbatch: /nonexistent/sbatch}\n");
  auto r = run_command(kRunner + " sweep " + spec + " --sweep-dir " + (tmp.path / "sw").string());
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.output.find("sbatch failed"), std::string::npos) << r.output;
  EXPECT_EQ(manifest(tmp.path / "sw")["trials"][0]["status"], "pending");
}

// --- real local sweeps --------------------------------------------------------------------------

// local --dry-run lists the commands
TEST(SweepLocal, DryRunListsTheTrialCommandsAndRunsNothing) {
  TempDir tmp;
  std::string local = write_spec(tmp.path, "l.yaml", kFast + "sweep:\n  train.iterations: [2, 3]\n");
  fs::path dir = tmp.path / "sweep";
  auto r = run_command(kRunner + " sweep " + local + " --dry-run --sweep-dir " + dir.string());
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find(" run " + kBase), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("train.iterations=3 --run-dir " + (dir / "trial_1").string()), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir / "trial_0"));
}

TEST(SweepLocal, RealSweepOnPointMassRunsEveryTrialWritesTheReportAndRerunsNothing) {
  TempDir tmp;
  std::string spec = write_spec(tmp.path, "pm.yaml",
                                kFast + "sweep:\n  train.iterations: [1, 3]\nseeds: [0, 1]\nthreads: 1\nparallel: 2\n");
  fs::path dir = tmp.path / "sweep";
  auto r = run_command(kRunner + " sweep " + spec + " --sweep-dir " + dir.string());
  ASSERT_EQ(r.status, 0) << r.output;
  json m = manifest(dir);
  ASSERT_EQ(m["trials"].size(), 4u);
  EXPECT_EQ(m["objective"], "stages.eval_trained.mean_reward");
  EXPECT_EQ(m["swept"], json({"train.iterations", "seed"}));
  for (const auto& t : m["trials"]) {
    EXPECT_EQ(t["status"], "done") << t.dump();
    EXPECT_TRUE(t["objective"].is_number()) << t.dump();
    EXPECT_EQ(t["attempts"], 1);
    fs::path rd = dir / t["run_dir"].get<std::string>();
    EXPECT_TRUE(fs::exists(rd / "summary.json"));
    EXPECT_TRUE(il::trial_run_complete(rd));
    std::string spec_yaml = il::read_file(rd / "spec.yaml");
    EXPECT_NE(spec_yaml.find("threads: 1"), std::string::npos);
  }
  EXPECT_EQ(m["trials"][3]["overrides"], json({"train.iterations=3", "seed=1"}));
  std::string s3 = il::read_file(dir / "trial_3" / "spec.yaml");
  EXPECT_NE(s3.find("iterations: 3"), std::string::npos) << s3;
  EXPECT_NE(s3.find("seed: 1"), std::string::npos) << s3;
  // the report was written at the end
  for (const char* f : {"report.md", "trials.csv", "settings.csv", "report.json", "objective_vs_train_iterations.dat",
                        "objective_vs_train_iterations.gp"})
    EXPECT_TRUE(fs::exists(dir / "report" / f)) << f;
  if (std::system("command -v gnuplot >/dev/null 2>&1") == 0) {
    EXPECT_GT(fs::file_size(dir / "report" / "objective_vs_train_iterations.png"), 1000u);
    EXPECT_TRUE(fs::exists(dir / "report" / "objective_vs_train_iterations.svg"));
  }
  json rep = json::parse(il::read_file(dir / "report" / "report.json"));
  ASSERT_EQ(rep["settings"].size(), 2u);
  EXPECT_EQ(rep["settings"][0]["n"], 2);
  double m0 = rep["settings"][0]["mean"], m1 = rep["settings"][1]["mean"];
  EXPECT_GE(m0, m1);  // sorted best first (direction max)
  EXPECT_LE(rep["settings"][0]["ci95_low"].get<double>(), m0);
  EXPECT_GE(rep["settings"][0]["ci95_high"].get<double>(), m0);
  // trials sorted by the objective
  for (std::size_t i = 1; i < rep["trials"].size(); ++i)
    EXPECT_GE(rep["trials"][i - 1]["objective"].get<double>(), rep["trials"][i]["objective"].get<double>());
  std::string md = il::read_file(dir / "report" / "report.md");
  EXPECT_NE(md.find("## Settings"), std::string::npos);
  EXPECT_NE(md.find("Best setting"), std::string::npos);
  // each setting's aggregate run report over its two seeds, linked from the sweep report
  EXPECT_NE(md.find("## Across seeds"), std::string::npos) << md;
  for (const auto& s : rep["settings"]) {
    ASSERT_TRUE(s["run_report"].is_string()) << s.dump();
    const std::string link = s["run_report"];
    EXPECT_NE(md.find("](" + link + ")"), std::string::npos) << link;
    const std::string agg = il::read_file(dir / "report" / link);
    EXPECT_NE(agg.find("Report: 2 runs"), std::string::npos) << agg.substr(0, 400);
    EXPECT_NE(agg.find("eval_trained"), std::string::npos);
  }
  // re-running a complete sweep runs nothing
  r = run_command(kRunner + " sweep " + spec + " --sweep-dir " + dir.string());
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("4 already done"), std::string::npos) << r.output;
  EXPECT_EQ(manifest(dir)["trials"][0]["attempts"], 1);
  // `runner sweep SWEEP_DIR --list` and --report
  r = run_command(kRunner + " sweep " + dir.string() + " --list");
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("train.iterations=3 seed=1"), std::string::npos) << r.output;
  fs::remove_all(dir / "report");
  r = run_command(kRunner + " sweep " + dir.string() + " --report");
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_TRUE(fs::exists(dir / "report" / "report.md"));
}

TEST(SweepLocal, CommandLineObjectiveIsRecordedAndAStageTheSpecLacksIsRefusedBeforeAnythingRuns) {
  TempDir tmp;
  std::string fast =
      " train.iterations=1,2 seed=0 eval_expert.seeds='\"1000:1002\"' eval_trained.seeds='\"1000:1002\"'"
      " train.population=4 train.episodes=1";
  fs::path dir = tmp.path / "sweep";
  auto r = run_command(kRunner + " sweep " + kBase + fast + " objective=stages.eval_traind.mean_reward --sweep-dir " +
                       dir.string());
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_NE(r.output.find("objective 'stages.eval_traind.mean_reward': no stage 'eval_traind'"), std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("eval_expert, train, eval_trained"), std::string::npos) << r.output;  // the stages it has
  EXPECT_FALSE(fs::exists(dir)) << "a sweep with a wrong objective started";
  r = run_command(kRunner + " sweep " + kBase + fast + " objective=mean_reward --dry-run");
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_NE(r.output.find("expected stages.<stage>.<key>"), std::string::npos) << r.output;
  r = run_command(kRunner + " sweep " + kBase + fast + " objective=stages.eval_trained.mean_reward direction=min " +
                  "--parallel 2 --sweep-dir " + dir.string());
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_EQ(r.output.find("no objective"), std::string::npos) << r.output;
  json m = manifest(dir);
  EXPECT_EQ(m["objective"], "stages.eval_trained.mean_reward");
  EXPECT_EQ(m["direction"], "min");
  for (const auto& t : m["trials"]) EXPECT_TRUE(t["objective"].is_number()) << t.dump();
}

TEST(SweepLocal, CommandLineSweepOfAnExperimentSpecRunsInAndResumesTheDefaultDirectory) {
  TempDir tmp;
  // results_dir points into the temp dir so the default sweep directory lands there
  auto r =
      run_command("cd " + tmp.path.string() + " && " + kRunner + " sweep " + kBase +
                  " train.iterations=1,2 seed=0 eval_expert.seeds='\"1000:1002\"' eval_trained.seeds='\"1000:1002\"'"
                  " train.population=4 train.episodes=1 --parallel 2");
  ASSERT_EQ(r.status, 0) << r.output;
  fs::path exp = tmp.path / "results" / "point_mass";
  ASSERT_TRUE(fs::exists(exp)) << r.output;
  std::vector<fs::path> dirs;
  for (const auto& e : fs::directory_iterator(exp)) dirs.push_back(e.path());
  ASSERT_EQ(dirs.size(), 1u);
  EXPECT_EQ(dirs[0].filename().string().rfind("sweep-point_mass-", 0), 0u) << dirs[0];
  json m = manifest(dirs[0]);
  ASSERT_EQ(m["trials"].size(), 2u);
  EXPECT_EQ(m["trials"][1]["overrides"], json({"train.iterations=2"}));  // one value: a fixed override
  EXPECT_EQ(m["spec"]["fixed_overrides"][0], "seed=0");
  EXPECT_EQ(count_status(m, "done"), 2);
  // No objective was given: the framework picks none (no stage name of its own); the trials ran
  // and the sweep says there is no best setting.
  EXPECT_NE(r.output.find("no objective given, so there is no best setting"), std::string::npos) << r.output;
  EXPECT_EQ(m["objective"], "");
  for (const auto& t : m["trials"]) EXPECT_TRUE(t["objective"].is_null()) << t.dump();
  // and so does its report: no objective named, no best setting, no objective figure
  const std::string report = il::read_file(dirs[0] / "report" / "report.md");
  EXPECT_NE(report.find("No objective was given"), std::string::npos) << report;
  EXPECT_EQ(report.find("Best setting"), std::string::npos) << report;
  EXPECT_EQ(report.find("eval_trained.mean_reward`"), std::string::npos) << report;
  EXPECT_FALSE(fs::exists(dirs[0] / "report" / "objective_vs_seed.gp"));
  // the same command again resumes the same directory
  r = run_command("cd " + tmp.path.string() + " && " + kRunner + " sweep " + kBase +
                  " train.iterations=1,2 seed=0 eval_expert.seeds='\"1000:1002\"' eval_trained.seeds='\"1000:1002\"'"
                  " train.population=4 train.episodes=1");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("2 already done, 0 invalid, 0 to run"), std::string::npos) << r.output;
}

TEST(SweepLocal, FailedTrialsAreIsolatedAndRetried) {
  TempDir tmp;
  // trial 2 has an out-of-range value (fails validation: never launched), trial 1 a checkpoint
  // that is not one (its run fails in eval_trained); the others complete.
  std::string spec =
      write_spec(tmp.path, "f.yaml",
                 kFast + "sweep:\n  train.iterations: [1, -4]\n  eval_trained.checkpoint: [\"@train/policy\", " +
                     kBase + "]\nthreads: 1\nparallel: 2\n");
  fs::path dir = tmp.path / "sweep";
  auto r = run_command(kRunner + " sweep " + spec + " --sweep-dir " + dir.string());
  EXPECT_EQ(r.status, 1) << r.output;
  json m = manifest(dir);
  ASSERT_EQ(m["trials"].size(), 4u);
  // order: (1, ok) (1, bad) (-4, ok) (-4, bad)
  EXPECT_EQ(m["trials"][0]["status"], "done") << m.dump(2);
  EXPECT_EQ(m["trials"][1]["status"], "failed") << m.dump(2);
  EXPECT_NE(m["trials"][1]["error"].get<std::string>().find("not a policy checkpoint"), std::string::npos)
      << m["trials"][1]["error"];
  EXPECT_EQ(m["trials"][2]["status"], "invalid");
  EXPECT_NE(m["trials"][2]["error"].get<std::string>().find("iterations"), std::string::npos)
      << m["trials"][2]["error"];
  EXPECT_EQ(m["trials"][0]["error"], nullptr);
  EXPECT_FALSE(fs::exists(dir / "trial_2"));
  EXPECT_TRUE(m["trials"][1]["objective"].is_null());
  EXPECT_TRUE(fs::exists(dir / "trial_1" / "runner.out"));
  std::string md = il::read_file(dir / "report" / "report.md");
  EXPECT_NE(md.find("## Failures"), std::string::npos);
  // re-running retries the failed trial (and only it): still failing, attempts counted
  r = run_command(kRunner + " sweep " + spec + " --sweep-dir " + dir.string());
  EXPECT_EQ(r.status, 1);
  m = manifest(dir);
  EXPECT_EQ(m["trials"][0]["attempts"], 1);
  EXPECT_EQ(m["trials"][1]["attempts"], 2);
  EXPECT_EQ(m["trials"][1]["status"], "failed");
  EXPECT_TRUE(fs::exists(dir / ".attempts" / "trial_1.1" / "state.json"));  // the first attempt, kept
}

TEST(SweepLocal, KilledSweepResumesWithoutRerunningCompletedTrials) {
  TempDir tmp;
  std::string spec = write_spec(tmp.path, "k.yaml",
                                "overrides: [eval_expert.seeds=\"1000:1020\", eval_trained.seeds=\"1000:1020\"]\n"
                                "sweep:\n  train.iterations: [6, 7, 8, 9, 10]\nthreads: 1\nparallel: 1\n");
  fs::path dir = tmp.path / "sweep";
  pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    int null = ::open("/dev/null", O_WRONLY);
    ::dup2(null, 1);
    ::dup2(null, 2);
    ::execl(kRunner.c_str(), kRunner.c_str(), "sweep", spec.c_str(), "--sweep-dir", dir.c_str(), "--no-report",
            nullptr);
    ::_exit(127);
  }
  // kill -9 the sweep once the first trial is done and the second has started
  bool killed = false;
  int killed_trial = -1;
  for (int i = 0; i < 3000 && !killed; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
    try {
      json m = manifest(dir);
      int running = -1;
      for (const auto& t : m["trials"])
        if (t["status"] == "running") running = t["index"];
      // ... and its run has started (an unfinished run directory to retry)
      if (count_status(m, "done") >= 1 && running >= 0 &&
          fs::exists(dir / ("trial_" + std::to_string(running)) / "state.json")) {
        killed_trial = running;
        ::kill(pid, SIGKILL);
        killed = true;
      }
    } catch (...) {}
  }
  int st = 0;
  ::waitpid(pid, &st, 0);
  ASSERT_TRUE(killed) << "the sweep finished before it could be killed";
  ASSERT_TRUE(WIFSIGNALED(st));
  json before = manifest(dir);
  int done_before = count_status(before, "done");
  ASSERT_GE(done_before, 1);
  ASSERT_LT(done_before, 5);
  std::map<int, fs::file_time_type> done_mtime;
  for (const auto& t : before["trials"])
    if (t["status"] == "done")
      done_mtime[t["index"]] = fs::last_write_time(dir / t["run_dir"].get<std::string>() / "state.json");
  // the killed sweep's trial process died with it (PR_SET_PDEATHSIG): nothing keeps running
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  auto r = run_command(kRunner + " sweep " + spec + " --sweep-dir " + dir.string());
  ASSERT_EQ(r.status, 0) << r.output;
  json after = manifest(dir);
  EXPECT_EQ(count_status(after, "done"), 5) << after.dump(2);
  for (const auto& [idx, mt] : done_mtime) {
    EXPECT_EQ(after["trials"][idx]["attempts"], 1) << idx;
    EXPECT_EQ(fs::last_write_time(dir / ("trial_" + std::to_string(idx)) / "state.json"), mt) << idx;
  }
  EXPECT_NE(r.output.find(std::to_string(done_before) + " already done"), std::string::npos) << r.output;
  EXPECT_EQ(after["trials"][killed_trial]["attempts"], 2);
  EXPECT_TRUE(fs::exists(dir / ".attempts" / ("trial_" + std::to_string(killed_trial) + ".1")));
}

TEST(SweepLocal, TrialOptionRunsOnlyThatTrialOnceAndRejectsAMissingIndex) {
  TempDir tmp;
  std::string spec = write_spec(tmp.path, "t.yaml", kFast + "sweep:\n  train.iterations: [1, 2]\nthreads: 1\n");
  fs::path dir = tmp.path / "sweep";
  auto r = run_command(kRunner + " sweep " + spec + " --trial 1 --sweep-dir " + dir.string());
  ASSERT_EQ(r.status, 0) << r.output;
  json m = manifest(dir);
  EXPECT_EQ(m["trials"][0]["status"], "pending");
  EXPECT_EQ(m["trials"][1]["status"], "done");
  // by sweep directory (what a Slurm array task runs); a finished trial is not run again
  r = run_command(kRunner + " sweep " + dir.string() + " --trial 0");
  ASSERT_EQ(r.status, 0) << r.output;
  r = run_command(kRunner + " sweep " + dir.string() + " --trial 0");
  EXPECT_NE(r.output.find("already done"), std::string::npos) << r.output;
  m = manifest(dir);
  EXPECT_EQ(count_status(m, "done"), 2);
  EXPECT_EQ(m["trials"][0]["attempts"], 1);
  r = run_command(kRunner + " sweep " + dir.string() + " --trial 5");
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.output.find("no trial 5"), std::string::npos) << r.output;
  // resuming from the directory runs nothing more
  r = run_command(kRunner + " sweep " + dir.string());
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("2 already done"), std::string::npos) << r.output;
}

// --- a real single-node Slurm cluster -----------------------------------------------------------

TEST(SweepSlurm, RealSlurmClusterRunsEveryTrialAndResubmitsNothingWhenDone) {
  if (std::system("command -v sbatch >/dev/null 2>&1 && command -v slurmctld >/dev/null 2>&1 && command -v munged "
                  ">/dev/null 2>&1") != 0)
    GTEST_SKIP() << "Slurm is not installed (sbatch, slurmctld, munged): the real-Slurm sweep test is skipped; "
                    "install slurm-wlm and munge to run it (the dry-run and script tests always run)";
  if (::geteuid() != 0) GTEST_SKIP() << "the single-node Slurm test starts slurmd, which needs root: skipped";
  TempDir tmp;
  std::string script = IL_TEST_SLURM_SCRIPT;
  auto up = run_command(script + " start " + (tmp.path / "slurm").string());
  if (up.status != 0) {
    run_command(script + " stop " + (tmp.path / "slurm").string());
    GTEST_SKIP() << "could not start a single-node Slurm cluster on localhost; skipped:\n" << up.output;
  }
  struct Stop {
    std::string cmd;
    ~Stop() { std::system(cmd.c_str()); }
  } stop{script + " stop " + (tmp.path / "slurm").string() + " >/dev/null 2>&1"};
  std::string env = ". " + (tmp.path / "slurm" / "env.sh").string() + " && ";
  std::string spec = write_spec(tmp.path, "slurm.yaml",
                                kFast +
                                    "sweep:\n  train.iterations: [1, 2]\nseeds: [0, 1]\nthreads: 1\n"
                                    "launcher: {name: slurm, cpus: 1, mem: 200M, time: \"00:05:00\"}\n");
  fs::path dir = tmp.path / "sweep";
  auto r = run_command(env + "timeout 240 " + kRunner + " sweep " + spec + " --wait --sweep-dir " + dir.string());
  std::string diag;
  for (const auto& e : fs::directory_iterator(tmp.path / "slurm"))
    if (e.path().extension() == ".log")
      diag += "--- " + e.path().string() + "\n" + il::read_file(e.path()).substr(0, 3000);
  ASSERT_EQ(r.status, 0) << r.output << diag;
  json m = manifest(dir);
  EXPECT_EQ(count_status(m, "done"), 4) << m.dump(2);
  ASSERT_TRUE(m.contains("slurm"));
  std::string job = m["slurm"]["jobs"][0]["job_id"];
  for (const auto& t : m["trials"]) {
    EXPECT_EQ(t["slurm_job_id"], job) << t.dump();
    EXPECT_TRUE(t["objective"].is_number());
  }
  EXPECT_TRUE(fs::exists(dir / "sweep.sbatch"));
  EXPECT_TRUE(fs::exists(dir / "report" / "report.md"));
  // resubmitting a finished sweep submits nothing
  r = run_command(env + kRunner + " sweep " + spec + " --wait --sweep-dir " + dir.string());
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("nothing to submit"), std::string::npos) << r.output;
}

TEST(SweepExpand, EditingAFileTheBaseIncludesMakesAnotherSweep) {
  TempDir tmp;
  il::test::write_text(tmp / "part.yaml", "iterations: 2\n");
  il::test::write_text(tmp / "base.yaml", "include: " + kBase + "\ntrain: {include: part.yaml}\n");
  auto id = [&] {
    il::SweepSpec s = il::parse_sweep_spec(
        "base: " + (tmp / "base.yaml").string() + "\nsweep:\n  train.population: [8]\n", "s.yaml", *tmp, {});
    il::SweepOptions opt;
    opt.dry_run = true;
    return il::prepare_sweep(s, il::test::registry(), opt).id;
  };
  const std::string first = id();
  EXPECT_EQ(id(), first);  // the same files: the same sweep (a re-run resumes it)
  il::test::write_text(tmp / "part.yaml", "iterations: 3\n");
  EXPECT_NE(id(), first);
}
