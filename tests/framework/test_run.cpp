// The runner end to end: run directories, malformed specs, resume, plugin listing, help, determinism,
// the stage cache.
#include <gtest/gtest.h>

#include <algorithm>
#include <nlohmann/json.hpp>

#include "il/files.h"
#include "il/metrics.h"
#include "il_test/support.h"

namespace fs = std::filesystem;
using namespace il::test;

using nlohmann::json;

namespace {

const char* kSpec = R"(experiment: e2e
env: {plugin: point_mass, max_steps: 60}
stages: [expert, train, trained]
expert: {plugin: evaluator, policy: {plugin: reach_controller}, seeds: "100:110"}
train: {plugin: cem, iterations: 3, population: 8, episodes: 2}
trained: {plugin: evaluator, checkpoint: "@train/policy", seeds: "100:110"}
)";

json read_json(const fs::path& p) { return json::parse(il::read_file(p)); }

// kSpec with a value of the wrong type on line 5, written to bad.yaml in `d`.
fs::path write_invalid_spec(const TempDir& d) {
  std::string bad = kSpec;
  bad.replace(bad.find("iterations: 3"), 13, "iterations: x");
  write_text(d.path / "bad.yaml", bad);
  return d.path / "bad.yaml";
}

// The runner command for kSpec with its train stage cached (the spec and the results in `d`).
std::string cached_run_command(const TempDir& d) {
  std::string spec = kSpec;
  spec.replace(spec.find("train: {plugin: cem,"), 20, "train: {plugin: cem, cache: true,");
  write_text(d.path / "spec.yaml", spec);
  return runner() + " " + (d.path / "spec.yaml").string() + " results_dir=" + (d.path / "results").string();
}

}  // namespace

TEST(Runner, RunWritesTheRunDirectory) {
  TempDir d;
  write_text(d.path / "spec.yaml", kSpec);
  auto r =
      run_command(runner() + " " + (d.path / "spec.yaml").string() + " results_dir=" + (d.path / "results").string());
  ASSERT_EQ(r.status, 0) << r.output;
  fs::path exp = d.path / "results" / "e2e";
  ASSERT_TRUE(fs::is_directory(exp));
  fs::path run = fs::directory_iterator(exp)->path();
  for (auto f : {"spec.yaml", "log.txt", "metrics.jsonl", "summary.json", "state.json", "train/policy/policy.json",
                 "train/policy/linear.json", "expert/eval.json", "trained/eval.json"})
    EXPECT_TRUE(fs::exists(run / f)) << f;
  auto summary = read_json(run / "summary.json");
  EXPECT_EQ(summary["stages"]["expert"]["episodes"], 10);
  EXPECT_TRUE(summary["stages"]["trained"].contains("ci95_low"));
  auto recs = il::read_metrics(run / "metrics.jsonl");
  int train_records = 0;
  for (const auto& rec : recs) train_records += rec.stage == "train";
  EXPECT_EQ(train_records, 3);
  // The saved spec is the resolved one: it names every default.
  EXPECT_NE(il::read_file(run / "spec.yaml").find("population: 8"), std::string::npos);
  EXPECT_NE(il::read_file(run / "spec.yaml").find("elite_frac"), std::string::npos);
}

TEST(Runner, InvalidSpecExitsWithStatus2NamingThePositionAndWritesNothing) {
  TempDir d;
  const fs::path bad = write_invalid_spec(d);
  auto r = run_command(runner() + " " + bad.string() + " results_dir=" + (d.path / "results").string());
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("bad.yaml:5:"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("train.iterations"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(d.path / "results"));
}

TEST(Runner, MalformedYamlExitsWithStatus2) {
  TempDir d;
  write_text(d.path / "broken.yaml", "experiment: [unclosed\n");
  auto r = run_command(runner() + " " + (d.path / "broken.yaml").string());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find("malformed YAML"), std::string::npos) << r.output;
}

TEST(Runner, MissingSpecFileExitsWithStatus2NamingIt) {
  TempDir d;
  auto r = run_command(runner() + " " + (d.path / "missing.yaml").string());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find("missing.yaml"), std::string::npos) << r.output;
}

TEST(Runner, ValidateOfAnInvalidSpecExitsWithStatus2) {
  TempDir d;
  auto r = run_command(runner() + " validate " + write_invalid_spec(d).string());
  EXPECT_EQ(r.status, 2);
}

TEST(Runner, ResumeSkipsDoneStagesRerunsFromOrOnlyStagesAndResumesAFailedRun) {
  TempDir d;
  write_text(d.path / "spec.yaml", kSpec);
  fs::path run = d.path / "run";
  auto r = run_command(runner() + " " + (d.path / "spec.yaml").string() + " --run-dir " + run.string());
  ASSERT_EQ(r.status, 0) << r.output;
  auto before = il::read_metrics(run / "metrics.jsonl").size();
  r = run_command(runner() + " resume " + run.string());
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("stage train: already done, skipped"), std::string::npos) << r.output;
  EXPECT_EQ(il::read_metrics(run / "metrics.jsonl").size(), before);
  // --from re-runs a stage and everything after it; their earlier records are dropped, so the
  // file holds each record once (the same ones: same spec and seed).
  const std::string records_before = il::read_file(run / "metrics.jsonl");
  r = run_command(runner() + " resume " + run.string() + " --from train");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("stage train (cem): started"), std::string::npos) << r.output;
  auto after_from = il::read_metrics(run / "metrics.jsonl").size();
  EXPECT_EQ(after_from, before);
  // --only re-runs one stage alone: the evaluation of the trained policy, nothing else.
  r = run_command(runner() + " resume " + run.string() + " --only trained");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("stage expert: already done, skipped"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("stage train: already done, skipped"), std::string::npos) << r.output;
  // Its earlier record is replaced, not doubled: the same records as before, in the order the
  // run now wrote them.
  const auto after_only = il::read_metrics(run / "metrics.jsonl");
  EXPECT_EQ(after_only.size(), after_from);
  EXPECT_EQ(std::count_if(after_only.begin(), after_only.end(), [](const auto& m) { return m.stage == "trained"; }), 1);
  // A failed stage is recorded; the run can be resumed after fixing the cause.
  std::string failing = kSpec;
  failing.replace(failing.find("\"@train/policy\""), 15, "\"" + (d.path / "spec.yaml").string() + "\"");
  write_text(d.path / "failing.yaml", failing);
  fs::path run2 = d.path / "run2";
  r = run_command(runner() + " " + (d.path / "failing.yaml").string() + " --run-dir " + run2.string());
  EXPECT_EQ(r.status, 1) << r.output;
  auto state = read_json(run2 / "state.json");
  EXPECT_EQ(state["stages"]["trained"]["status"], "failed");
  EXPECT_EQ(state["stages"]["train"]["status"], "done");
  EXPECT_NE(state["stages"]["trained"]["error"].get<std::string>().find("not a policy checkpoint"), std::string::npos);
  // A run interrupted before its later stages started resumes (they have no record yet).
  auto st = read_json(run2 / "state.json");
  st["stages"].erase("trained");
  st["stages"]["train"] = nullptr;
  il::write_file_atomic(run2 / "state.json", st.dump());
  r = run_command(runner() + " resume " + run2.string());
  EXPECT_EQ(r.status, 1) << r.output;  // the same failure, reached again
  EXPECT_NE(r.output.find("stage train (cem): started"), std::string::npos) << r.output;
}

TEST(Runner, SameSeedGivesTheSameNumbersAndAnotherSeedDifferentOnes) {
  TempDir d;
  write_text(d.path / "spec.yaml", kSpec);
  for (auto name : {"a", "b"})
    ASSERT_EQ(
        run_command(runner() + " " + (d.path / "spec.yaml").string() + " --run-dir " + (d.path / name).string()).status,
        0);
  auto sa = read_json(d.path / "a" / "summary.json"), sb = read_json(d.path / "b" / "summary.json");
  EXPECT_EQ(sa["stages"]["trained"]["mean_reward"], sb["stages"]["trained"]["mean_reward"]);
  EXPECT_EQ(il::read_file(d.path / "a/train/policy/linear.json"), il::read_file(d.path / "b/train/policy/linear.json"));
  auto r =
      run_command(runner() + " " + (d.path / "spec.yaml").string() + " seed=1 --run-dir " + (d.path / "c").string());
  ASSERT_EQ(r.status, 0);
  EXPECT_NE(il::read_file(d.path / "a/train/policy/linear.json"), il::read_file(d.path / "c/train/policy/linear.json"));
}

TEST(Runner, PluginsCommandListsEveryPluginWithItsParameters) {
  auto r = run_command(runner() + " plugins");
  ASSERT_EQ(r.status, 0) << r.output;
  for (auto n : {"point_mass", "reach_controller", "linear", "cem", "evaluator", "max_steps", "environments:"})
    EXPECT_NE(r.output.find(n), std::string::npos) << n;
}

TEST(Runner, PluginsCommandWithANameDocumentsThatPlugin) {
  auto r = run_command(runner() + " plugins point_mass");
  ASSERT_EQ(r.status, 0);
  EXPECT_NE(r.output.find("goal_radius"), std::string::npos);
  EXPECT_NE(r.output.find("Observation 'state'"), std::string::npos);
}

TEST(Runner, PluginsCommandWithAnUnknownNameFails) {
  auto r = run_command(runner() + " plugins nope");
  EXPECT_NE(r.status, 0);
}

TEST(Runner, HelpOfEveryCommandExitsZero) {
  for (auto cmd : {" --help", " run --help", " validate --help", " plugins --help", " resume --help"})
    EXPECT_EQ(run_command(runner() + cmd).status, 0) << cmd;
}

TEST(Runner, CachedStageIsReusedByAnIdenticalRunButNotWithAnotherParameterValue) {
  TempDir d;
  const std::string base = cached_run_command(d);
  auto r1 = run_command(base + " --run-dir " + (d.path / "a").string());
  ASSERT_EQ(r1.status, 0) << r1.output;
  EXPECT_NE(r1.output.find("outputs cached in"), std::string::npos) << r1.output;
  auto r2 = run_command(base + " --run-dir " + (d.path / "b").string());
  ASSERT_EQ(r2.status, 0) << r2.output;
  EXPECT_NE(r2.output.find("stage train: reused the cached outputs"), std::string::npos) << r2.output;
  EXPECT_EQ(il::read_file(d.path / "a/train/policy/linear.json"), il::read_file(d.path / "b/train/policy/linear.json"));
  EXPECT_EQ(read_json(d.path / "a/summary.json")["stages"]["trained"]["mean_reward"],
            read_json(d.path / "b/summary.json")["stages"]["trained"]["mean_reward"]);
  // Another parameter value is another cache entry.
  auto r3 = run_command(base + " train.iterations=2 --run-dir " + (d.path / "c").string());
  ASSERT_EQ(r3.status, 0) << r3.output;
  EXPECT_EQ(r3.output.find("reused the cached outputs"), std::string::npos);
}

TEST(Runner, CachedStageCannotTakeTheRunsArtifacts) {
  TempDir d;
  auto r4 = run_command(cached_run_command(d) + " trained.cache=true --run-dir " + (d.path / "e").string());
  EXPECT_EQ(r4.status, 2) << r4.output;
  EXPECT_NE(r4.output.find("cannot take artifacts"), std::string::npos) << r4.output;
}
