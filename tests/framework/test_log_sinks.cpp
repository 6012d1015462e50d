// The metrics sinks besides JSON Lines (progress.csv, TensorBoard event files, decoded here with
// an independent reader) and run.json, the run's provenance.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <map>
#include <nlohmann/json.hpp>
#include <set>

#include "il/error.h"
#include "il/files.h"
#include "il/metrics.h"
#include "il_test/log_files.h"
#include "il_test/support.h"
#include "log_sinks.h"
#include "provenance.h"

namespace fs = std::filesystem;
using namespace il::test;
using nlohmann::json;

namespace {

const char* kSpec = R"(experiment: sinks
env: {plugin: point_mass, max_steps: 40}
stages: [expert, train, trained]
expert: {plugin: evaluator, policy: {plugin: reach_controller}, seeds: "100:104"}
train: {plugin: cem, iterations: 4, population: 8, episodes: 2}
trained: {plugin: evaluator, checkpoint: "@train/policy", seeds: "100:104"}
)";

// Runs kSpec (plus `extra` arguments) into d/run; returns the run directory.
fs::path run_spec(const TempDir& d, const std::string& extra = "", const std::string& spec = kSpec) {
  write_text(d.path / "spec.yaml", spec);
  auto r = run_command(runner() + " " + shell_quote((d.path / "spec.yaml").string()) + " --run-dir " +
                       shell_quote((d.path / "run").string()) + " " + extra);
  EXPECT_EQ(r.status, 0) << r.output;
  return d.path / "run";
}

}  // namespace

TEST(LogSinks, Crc32cGivesTheStandardCheckValue) {
  EXPECT_EQ(il::detail::crc32c("123456789"), 0xE3069283u);
  EXPECT_EQ(il::detail::crc32c(""), 0u);
  EXPECT_EQ(il::detail::crc32c(std::string(32, '\0')), 0x8A9136AAu);  // RFC 3720 B.4
  // Incremental use continues the checksum.
  EXPECT_EQ(il::detail::crc32c("6789", il::detail::crc32c("12345")), 0xE3069283u);
  EXPECT_EQ(il::detail::masked_crc32c("123456789"), ((0xE3069283u >> 15) | (0xE3069283u << 17)) + 0xa282ead8u);
}

TEST(LogSinks, Sha256MatchesTheFipsExamples) {
  EXPECT_EQ(il::detail::sha256_hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_EQ(il::detail::sha256_hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(il::detail::sha256_hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"),
            "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
  EXPECT_EQ(il::detail::sha256_hex(std::string(1000000, 'a')),
            "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
}

// SB3's semantics: the header is the union of the keys so far; a new key rewrites the file with
// the earlier rows padded; RL records get time/total_timesteps.
TEST(LogSinks, CsvHeaderGrowsAndEarlierRowsArePadded) {
  TempDir d;
  {
    il::detail::CsvSink csv(d.path);
    const std::string stage = "ppo";
    il::MetricList a = {{"train/loss", 0.5}}, b = {{"train/loss", 0.25}, {"time/fps", 100}},
                   c = {{"rollout/ep_rew_mean", std::nan("")}};
    csv.write({stage, 0, 0.1, 1.0, a});
    csv.write({stage, 64, 0.2, 2.0, b});
    csv.write({stage, 128, 0.3, 3.0, c});
  }
  auto rows = read_csv(d.path / "ppo" / "progress.csv");
  ASSERT_EQ(rows.size(), 4u);
  EXPECT_EQ(rows[0], (std::vector<std::string>{"step", "time", "train/loss", "time/total_timesteps", "time/fps",
                                               "rollout/ep_rew_mean"}));
  EXPECT_EQ(rows[1], (std::vector<std::string>{"0", "0.1", "0.5", "", "", ""}));
  EXPECT_EQ(rows[2], (std::vector<std::string>{"64", "0.2", "0.25", "64", "100", ""}));
  EXPECT_EQ(rows[3], (std::vector<std::string>{"128", "0.3", "", "128", "", "nan"}));

  // A later writer (a resumed stage) continues the file and its header.
  {
    il::detail::CsvSink csv(d.path);
    il::MetricList e = {{"train/loss", 1}};
    csv.write({"ppo", 192, 0.4, 4.0, e});
  }
  rows = read_csv(d.path / "ppo" / "progress.csv");
  ASSERT_EQ(rows.size(), 5u);
  EXPECT_EQ(rows[4], (std::vector<std::string>{"192", "0.4", "1", "", "", ""}));
}

TEST(LogSinks, CsvRowCutShortByACrashIsDroppedWhenTheFileIsContinued) {
  TempDir d;
  write_text(d.path / "s" / "progress.csv", "step,time,x\n0,0.1,1\n1,0.2,");
  {
    il::detail::CsvSink csv(d.path);
    il::MetricList m = {{"x", 3}};
    csv.write({"s", 2, 0.3, 3.0, m});
  }
  EXPECT_EQ(il::read_file(d.path / "s" / "progress.csv"), "step,time,x\n0,0.1,1\n2,0.3,3\n");
}

// The journal: rewinding to a mark cuts metrics.jsonl and the TensorBoard file back to it and
// rebuilds progress.csv from what is left; later records follow in a new event file.
TEST(LogSinks, RewindToAMarkCutsEverySinkBackToIt) {
  TempDir d;
  il::MetricList one = {{"x", 1}}, two = {{"x", 2}, {"y", 3}};
  {
    il::MetricsWriter w(d.path / "metrics.jsonl");
    for (const char* sink : {"csv", "tensorboard"}) w.add_sink(il::detail::make_log_sink(sink, d.path));
    w.write("a", 0, one);
    w.write("a", 1, one);
    const nlohmann::json mark = w.mark();
    w.write("a", 2, two);  // a killed attempt's records after the mark
    w.write("b", 0, two);
    w.rewind(mark);
    EXPECT_EQ(il::read_metrics(d.path / "metrics.jsonl").size(), 2u);
    EXPECT_FALSE(fs::exists(d.path / "b" / "progress.csv"));
    expect_sinks_equal_jsonl(d.path);
    w.write("a", 2, two);  // the resumed attempt
  }
  EXPECT_EQ(il::read_metrics(d.path / "metrics.jsonl").size(), 3u);
  expect_sinks_equal_jsonl(d.path, 2);
  EXPECT_EQ(read_csv(d.path / "a" / "progress.csv").size(), 4u);
}

// `runner resume --only` reruns one stage between others: its records leave every sink, the other
// stages' stay where they were (no mark can do that: later stages wrote after it).
TEST(LogSinks, DroppingAStageRemovesItsRecordsFromEverySinkAndKeepsTheOthers) {
  TempDir d;
  il::MetricList one = {{"x", 1}}, two = {{"x", 2}, {"y", 3}};
  {
    il::MetricsWriter w(d.path / "metrics.jsonl");
    for (const char* sink : {"csv", "tensorboard"}) w.add_sink(il::detail::make_log_sink(sink, d.path));
    w.write("a", 0, one);
    w.write("b", 0, two);
    w.write("a", 1, two);
    w.write("ab", 0, one);  // a stage whose name starts with the dropped one's
  }
  il::detail::drop_stage_records(d.path, "a");
  const auto left = il::read_metrics(d.path / "metrics.jsonl");
  ASSERT_EQ(left.size(), 2u);
  EXPECT_EQ(left[0].stage, "b");
  EXPECT_EQ(left[1].stage, "ab");
  EXPECT_FALSE(fs::exists(d.path / "a" / "progress.csv"));
  EXPECT_TRUE(fs::exists(d.path / "b" / "progress.csv"));
  expect_sinks_equal_jsonl(d.path);
  {  // the stage's new records follow, in a new event file
    il::MetricsWriter w(d.path / "metrics.jsonl");
    for (const char* sink : {"csv", "tensorboard"}) w.add_sink(il::detail::make_log_sink(sink, d.path));
    w.write("a", 0, one);
  }
  expect_sinks_equal_jsonl(d.path, 2);
}

// The files are read back from disk: a record cut short by a kill is dropped, anything else that
// is not what the runner writes is an error naming the file.
TEST(LogSinks, DroppingAStageFromMalformedFilesIsAnErrorNamingTheFile) {
  TempDir d;
  {
    il::MetricsWriter w(d.path / "metrics.jsonl");
    for (const char* sink : {"csv", "tensorboard"}) w.add_sink(il::detail::make_log_sink(sink, d.path));
    w.write("a", 0, {{"x", 1}});
    w.write("b", 0, {{"x", 2}});
  }
  fs::path events;
  for (const auto& e : fs::directory_iterator(d.path / "tensorboard")) events = e.path();
  std::string bytes = il::read_file(events);
  write_text(d.path / "metrics.jsonl", il::read_file(d.path / "metrics.jsonl") + "{\"stage\": \"a\", \"st");
  write_text(events, bytes + bytes.substr(0, 7));  // a torn last record
  il::detail::drop_stage_records(d.path, "a");
  EXPECT_EQ(il::read_metrics(d.path / "metrics.jsonl").size(), 1u);
  expect_sinks_equal_jsonl(d.path);

  std::string flipped = bytes;
  flipped[flipped.size() - 6] ^= 0x40;  // inside the last record's data: its CRC no longer matches
  write_text(events, flipped);
  try {
    il::detail::drop_stage_records(d.path, "b");
    FAIL() << "no error";
  } catch (const il::Error& e) {
    EXPECT_NE(std::string(e.what()).find(events.string()), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("CRC"), std::string::npos) << e.what();
  }
  write_text(d.path / "metrics.jsonl", "not json\n{\"stage\": \"b\", \"step\": 0, \"time\": 0}\n");
  try {
    il::detail::drop_stage_records(d.path, "b");
    FAIL() << "no error";
  } catch (const il::Error& e) {
    EXPECT_NE(std::string(e.what()).find("metrics.jsonl:1"), std::string::npos) << e.what();
  }
}

// A mark past the end of the file (it was edited or replaced) is an error, not a silent no-op.
TEST(LogSinks, RewindPastTheEndOfTheFileIsAnErrorNamingIt) {
  TempDir d;
  il::MetricsWriter w(d.path / "metrics.jsonl");
  try {
    w.rewind({{"metrics.jsonl", 100}, {"sinks", nlohmann::json::array()}});
    FAIL() << "no error";
  } catch (const il::Error& e) {
    EXPECT_NE(std::string(e.what()).find("metrics.jsonl"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("shorter than the mark"), std::string::npos) << e.what();
  }
}

// A whole run: every sink holds the same records as metrics.jsonl.
TEST(LogSinks, RunWritesCsvAndTensorBoardEqualToTheJsonl) {
  TempDir d;
  const fs::path run = run_spec(d);
  EXPECT_GE(il::read_metrics(run / "metrics.jsonl").size(), 6u);
  expect_sinks_equal_jsonl(run);
}

// `runner resume --only` through the runner: the rerun stage's records are in every sink once.
TEST(LogSinks, ResumeOnlyAStageKeepsEverySinkEqualToTheJsonl) {
  TempDir d;
  const fs::path run = run_spec(d);
  const auto before = il::read_metrics(run / "metrics.jsonl");
  auto r = run_command(runner() + " resume " + shell_quote(run.string()) + " --only train");
  ASSERT_EQ(r.status, 0) << r.output;
  const auto after = il::read_metrics(run / "metrics.jsonl");
  ASSERT_EQ(after.size(), before.size());
  const auto count = [](const auto& records, const std::string& stage) {
    return std::count_if(records.begin(), records.end(), [&](const auto& m) { return m.stage == stage; });
  };
  for (const char* stage : {"expert", "train", "trained"}) EXPECT_EQ(count(after, stage), count(before, stage));
  expect_sinks_equal_jsonl(run, 2);
}

// An RL stage (SB3's names): its CSV has time/total_timesteps = the record's step.
TEST(LogSinks, PpoRunDecodesToItsJsonlAndHasTotalTimesteps) {
  if (!fs::exists(plugin_dir() / "libil_ppo.so")) GTEST_SKIP() << "the ppo plugin is not built (no libtorch)";
  TempDir d;
  write_text(d.path / "ppo.yaml", R"(experiment: ppo_sinks
env: {plugin: point_mass, max_steps: 50}
stages: [train]
train: {plugin: ppo, policy: {plugin: mlp_actor_critic}, total_timesteps: 1024, n_envs: 2, n_steps: 128, batch_size: 64, n_epochs: 1}
)");
  const fs::path run = d.path / "run";
  auto r = run_command(runner() + " " + shell_quote((d.path / "ppo.yaml").string()) + " --run-dir " +
                       shell_quote(run.string()) + " threads=1");
  ASSERT_EQ(r.status, 0) << r.output;
  expect_sinks_equal_jsonl(run);
  auto rows = read_csv(run / "train" / "progress.csv");
  ASSERT_EQ(rows.size(), 5u);  // 1024 / (2 * 128) iterations
  auto col = std::find(rows[0].begin(), rows[0].end(), "time/total_timesteps") - rows[0].begin();
  ASSERT_LT(static_cast<std::size_t>(col), rows[0].size());
  for (std::size_t i = 1; i < rows.size(); ++i) {
    EXPECT_EQ(rows[i][col], rows[i][0]);
    EXPECT_EQ(std::stoll(rows[i][0]), static_cast<long long>(256 * i));
  }
}

TEST(LogSinks, LoggingKeyChoosesTheSinks) {
  TempDir d;
  const fs::path run = run_spec(d, "'logging=[jsonl, csv]'");
  EXPECT_TRUE(fs::exists(run / "metrics.jsonl"));
  EXPECT_TRUE(fs::exists(run / "train" / "progress.csv"));
  EXPECT_FALSE(fs::exists(run / "tensorboard"));
  EXPECT_NE(il::read_file(run / "spec.yaml").find("logging: [jsonl, csv]"), std::string::npos);
  // The default is not written out (older run directories' spec.yaml resolve to the same text) and
  // a resumed run keeps the choice.
  auto r = run_command(runner() + " resume " + shell_quote(run.string()) + " --from trained");
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_FALSE(fs::exists(run / "tensorboard"));

  TempDir d2;
  const fs::path only = run_spec(d2, "'logging=[jsonl]'");
  EXPECT_FALSE(fs::exists(only / "train" / "progress.csv"));
  EXPECT_FALSE(fs::exists(only / "tensorboard"));
  TempDir d3;
  const fs::path all = run_spec(d3);
  EXPECT_EQ(il::read_file(all / "spec.yaml").find("logging"), std::string::npos);
}

TEST(LogSinks, UnknownSinkAndMissingJsonlAreSpecErrorsWithPositions) {
  TempDir d;
  write_text(d.path / "bad.yaml", std::string(kSpec) + "logging: [jsonl, tensorbord]\n");
  auto r = run_command(runner() + " validate " + shell_quote((d.path / "bad.yaml").string()));
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("bad.yaml:7:18: error: logging[1]"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("did you mean 'tensorboard'"), std::string::npos) << r.output;

  write_text(d.path / "nojsonl.yaml", std::string(kSpec) + "logging: [csv, tensorboard]\n");
  r = run_command(runner() + " validate " + shell_quote((d.path / "nojsonl.yaml").string()));
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("nojsonl.yaml:7:10: error: logging: 'jsonl' cannot be left out"), std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("reports"), std::string::npos) << r.output;

  for (const std::string bad : {"logging: csv", "logging: [jsonl, jsonl]", "logging: []"}) {
    write_text(d.path / "b.yaml", std::string(kSpec) + bad + "\n");
    r = run_command(runner() + " validate " + shell_quote((d.path / "b.yaml").string()));
    EXPECT_EQ(r.status, 2) << bad << ": " << r.output;
    EXPECT_NE(r.output.find("b.yaml:7:"), std::string::npos) << r.output;
  }
}

// --- run.json -----------------------------------------------------------------------------------

TEST(Provenance, RunJsonRecordsCodeMachineCommandAndPlugins) {
  TempDir d;
  const fs::path run = run_spec(d, "seed=3");
  const json j = json::parse(il::read_file(run / "run.json"));
  for (const char* k : {"framework", "command", "cwd", "host", "cpu", "threads", "logging", "libraries", "plugins",
                        "start_time", "end_time", "outcome", "exit_status"})
    EXPECT_TRUE(j.contains(k)) << k;
  EXPECT_EQ(j["framework"]["version"], "0.1.0");
  const std::string commit = j["framework"]["git_commit"];
  EXPECT_TRUE(commit == "unknown" ||
              (commit.size() >= 7 && commit.find_first_not_of("0123456789abcdef") == std::string::npos))
      << commit;
  ASSERT_TRUE(j["command"].is_array());
  EXPECT_EQ(j["command"].back(), "seed=3");
  EXPECT_NE(j["command"][0].get<std::string>().find("runner"), std::string::npos);
  EXPECT_FALSE(j["host"].get<std::string>().empty());
  EXPECT_FALSE(j["cpu"]["model"].get<std::string>().empty());
  EXPECT_GE(j["cpu"]["cores"].get<int>(), 1);
  EXPECT_GE(j["threads"]["used"].get<int>(), 1);
  EXPECT_GE(j["threads"]["hardware"].get<int>(), 1);
  EXPECT_EQ(j["logging"], json::array({"jsonl", "csv", "tensorboard"}));
  EXPECT_EQ(j["outcome"], "completed");
  EXPECT_EQ(j["exit_status"], 0);
  EXPECT_EQ(j["resumed"], false);
  const std::string start = j["start_time"], end = j["end_time"];
  EXPECT_EQ(start.size(), 20u);
  EXPECT_EQ(start.back(), 'Z');
  EXPECT_LE(start, end);

  // The shared libraries by resolved file name: il_sdk's versioned file is among them.
  bool core = false;
  for (const auto& l : j["libraries"]) {
    const std::string name = l["name"], path = l["path"];
    EXPECT_NE(name.find(".so"), std::string::npos) << name;
    EXPECT_TRUE(fs::exists(path)) << path;
    core = core || name.rfind("libil_sdk.so.", 0) == 0;
  }
  EXPECT_TRUE(core) << j["libraries"].dump();

  // The plugins the run loaded, each with the SHA-256 that sha256sum computes.
  std::set<std::string> names;
  for (const auto& p : j["plugins"]) {
    names.insert(p["name"].get<std::string>());
    auto sum = run_command("sha256sum " + shell_quote(p["file"].get<std::string>()));
    ASSERT_EQ(sum.status, 0) << sum.output;
    EXPECT_EQ(sum.output.substr(0, 64), p["sha256"].get<std::string>()) << p.dump();
  }
  EXPECT_EQ(names, (std::set<std::string>{"cem", "evaluator", "linear", "point_mass", "reach_controller"}));
}

TEST(Provenance, FailedAndResumedRunsAreRecorded) {
  TempDir d;
  std::string failing = kSpec;
  write_text(d.path / "not_a_checkpoint", "x");
  failing.replace(failing.find("\"@train/policy\""), 15, "\"" + (d.path / "not_a_checkpoint").string() + "\"");
  write_text(d.path / "spec.yaml", failing);
  const fs::path run = d.path / "run";
  auto r = run_command(runner() + " " + shell_quote((d.path / "spec.yaml").string()) + " --run-dir " +
                       shell_quote(run.string()));
  ASSERT_EQ(r.status, 1) << r.output;
  json j = json::parse(il::read_file(run / "run.json"));
  EXPECT_EQ(j["outcome"], "failed");
  EXPECT_EQ(j["exit_status"], 1);
  EXPECT_NE(j["error"].get<std::string>().find("trained"), std::string::npos) << j["error"];
  EXPECT_TRUE(j["end_time"].is_string());

  r = run_command(runner() + " resume " + shell_quote(run.string()));
  ASSERT_EQ(r.status, 1) << r.output;
  j = json::parse(il::read_file(run / "run.json"));
  EXPECT_EQ(j["resumed"], true);
  ASSERT_TRUE(j["earlier"].is_array());
  ASSERT_EQ(j["earlier"].size(), 1u);
  EXPECT_EQ(j["earlier"][0]["outcome"], "failed");
  EXPECT_EQ(j["command"][1], "resume");

  // A start refused by the run directory (it already holds a run) leaves run.json alone.
  const std::string before = il::read_file(run / "run.json");
  r = run_command(runner() + " " + shell_quote((d.path / "spec.yaml").string()) + " --run-dir " +
                  shell_quote(run.string()));
  EXPECT_NE(r.status, 0);
  EXPECT_EQ(il::read_file(run / "run.json"), before);
}

TEST(Provenance, ReportListsTheProvenance) {
  TempDir d;
  const fs::path run = run_spec(d);
  auto r = run_command(runner() + " report --no-video " + shell_quote(run.string()));
  ASSERT_EQ(r.status, 0) << r.output;
  const json j = json::parse(il::read_file(run / "run.json"));
  const std::string md = il::read_file(run / "report.md"), html = il::read_file(run / "report.html");
  const std::string commit = "commit " + j["framework"]["git_commit"].get<std::string>();
  for (const std::string& text : {md, html}) {
    EXPECT_NE(text.find("Provenance"), std::string::npos);
    EXPECT_NE(text.find(commit), std::string::npos);
    EXPECT_NE(text.find("host " + j["host"].get<std::string>()), std::string::npos);
    EXPECT_NE(text.find(j["plugins"][0]["sha256"].get<std::string>()), std::string::npos);
    EXPECT_NE(text.find("completed (exit status 0)"), std::string::npos);
  }
}
