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

// --- an independent TFRecord / protobuf reader ----------------------------------------------------

uint32_t crc32c_bitwise(const std::string& s) {  // bit by bit, unlike the framework's table
  uint32_t c = 0xffffffffu;
  for (unsigned char b : s) {
    c ^= b;
    for (int k = 0; k < 8; ++k) c = (c >> 1) ^ (0x82F63B78u & (0u - (c & 1u)));
  }
  return ~c;
}
uint32_t masked(uint32_t c) { return ((c >> 15) | (c << 17)) + 0xa282ead8u; }
uint64_t le(const std::string& s, std::size_t at, int n) {
  uint64_t v = 0;
  for (int i = n - 1; i >= 0; --i) v = v << 8 | static_cast<unsigned char>(s.at(at + i));
  return v;
}

struct Field {
  int number = 0, wire = 0;
  uint64_t scalar = 0;  // varint, fixed64, fixed32
  std::string bytes;    // length-delimited
};
std::vector<Field> fields(const std::string& msg) {
  std::vector<Field> out;
  std::size_t p = 0;
  auto varint = [&] {
    uint64_t v = 0;
    for (int shift = 0;; shift += 7) {
      unsigned char b = static_cast<unsigned char>(msg.at(p++));
      v |= uint64_t(b & 0x7f) << shift;
      if (!(b & 0x80)) return v;
    }
  };
  while (p < msg.size()) {
    uint64_t k = varint();
    Field f;
    f.number = static_cast<int>(k >> 3), f.wire = static_cast<int>(k & 7);
    if (f.wire == 0) {
      f.scalar = varint();
    } else if (f.wire == 1) {
      f.scalar = le(msg, p, 8), p += 8;
    } else if (f.wire == 5) {
      f.scalar = le(msg, p, 4), p += 4;
    } else if (f.wire == 2) {
      std::size_t n = varint();
      f.bytes = msg.substr(p, n), p += n;
      EXPECT_EQ(f.bytes.size(), n);
    } else {
      ADD_FAILURE() << "unexpected wire type " << f.wire;
      break;
    }
    out.push_back(f);
  }
  return out;
}

struct Event {
  double wall_time = 0;
  int64_t step = 0;
  std::string file_version;
  std::vector<std::pair<std::string, float>> values;  // tag, simple_value
};

std::vector<Event> read_events(const fs::path& file) {
  const std::string data = il::read_file(file);
  std::vector<Event> out;
  std::size_t p = 0;
  while (p < data.size()) {
    EXPECT_GE(data.size() - p, 12u) << "truncated record header";
    const std::string len_bytes = data.substr(p, 8);
    const uint64_t len = le(data, p, 8);
    EXPECT_EQ(le(data, p + 8, 4), masked(crc32c_bitwise(len_bytes))) << "length CRC at " << p;
    const std::string body = data.substr(p + 12, len);
    EXPECT_EQ(body.size(), len);
    EXPECT_EQ(le(data, p + 12 + len, 4), masked(crc32c_bitwise(body))) << "data CRC at " << p;
    p += 12 + len + 4;
    Event e;
    for (const auto& f : fields(body)) {
      if (f.number == 1 && f.wire == 1) {
        std::memcpy(&e.wall_time, &f.scalar, 8);
      } else if (f.number == 2 && f.wire == 0) {
        e.step = static_cast<int64_t>(f.scalar);
      } else if (f.number == 3 && f.wire == 2) {
        e.file_version = f.bytes;
      } else if (f.number == 5 && f.wire == 2) {
        for (const auto& v : fields(f.bytes)) {
          EXPECT_EQ(v.number, 1);  // Summary.value
          std::string tag;
          float x = NAN;
          for (const auto& vf : fields(v.bytes)) {
            if (vf.number == 1 && vf.wire == 2) tag = vf.bytes;
            if (vf.number == 2 && vf.wire == 5) {
              uint32_t bits = static_cast<uint32_t>(vf.scalar);
              std::memcpy(&x, &bits, 4);
            }
          }
          e.values.emplace_back(tag, x);
        }
      } else {
        ADD_FAILURE() << "unexpected Event field " << f.number;
      }
    }
    out.push_back(e);
  }
  return out;
}

// --- a CSV reader (the values are numbers; quoted header cells are not expected here) -----------

std::vector<std::vector<std::string>> read_csv(const fs::path& file) {
  std::vector<std::vector<std::string>> rows;
  std::string text = il::read_file(file);
  EXPECT_TRUE(!text.empty() && text.back() == '\n');
  std::size_t p = 0;
  while (p < text.size()) {
    std::size_t nl = text.find('\n', p);
    std::string line = text.substr(p, nl - p);
    p = nl + 1;
    std::vector<std::string> cells(1);
    for (char c : line) {
      if (c == ',')
        cells.emplace_back();
      else
        cells.back().push_back(c);
    }
    rows.push_back(cells);
  }
  return rows;
}

bool same(double a, double b) { return (std::isnan(a) && std::isnan(b)) || a == b; }

// Every sink of a run holds the same records as its metrics.jsonl.
void expect_sinks_equal_jsonl(const fs::path& run) {
  const auto records = il::read_metrics(run / "metrics.jsonl");
  ASSERT_FALSE(records.empty());
  std::set<std::string> stages;
  for (const auto& r : records) stages.insert(r.stage);

  // TensorBoard: one file, the file_version event, then one event per record, in order.
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(run / "tensorboard")) files.push_back(e.path());
  ASSERT_EQ(files.size(), 1u);
  EXPECT_EQ(files[0].filename().string().rfind("events.out.tfevents.", 0), 0u) << files[0];
  const auto events = read_events(files[0]);
  ASSERT_EQ(events.size(), records.size() + 1);
  EXPECT_EQ(events[0].file_version, "brain.Event:2");
  EXPECT_TRUE(events[0].values.empty());
  const double now = static_cast<double>(std::time(nullptr));
  for (std::size_t i = 0; i < records.size(); ++i) {
    const auto& r = records[i];
    const auto& e = events[i + 1];
    EXPECT_EQ(e.step, r.step) << i;
    EXPECT_GT(e.wall_time, now - 600);
    EXPECT_LE(e.wall_time, now + 1);
    EXPECT_GE(e.wall_time, events[i].wall_time);
    ASSERT_EQ(e.values.size(), r.values.size()) << i;
    std::map<std::string, float> got(e.values.begin(), e.values.end());
    for (const auto& [k, v] : r.values) {
      ASSERT_TRUE(got.count(r.stage + "/" + k)) << r.stage + "/" + k;
      EXPECT_TRUE(same(got[r.stage + "/" + k], static_cast<float>(v))) << k << " " << v;
    }
  }

  // progress.csv per stage: header step, time + the union of keys; one row per record.
  for (const std::string& stage : stages) {
    auto rows = read_csv(run / stage / "progress.csv");
    std::vector<const il::MetricRecord*> mine;
    for (const auto& r : records)
      if (r.stage == stage) mine.push_back(&r);
    ASSERT_EQ(rows.size(), mine.size() + 1) << stage;
    const auto& head = rows[0];
    ASSERT_GE(head.size(), 2u);
    EXPECT_EQ(head[0], "step");
    EXPECT_EQ(head[1], "time");
    std::set<std::string> keys;
    for (const auto* r : mine)
      for (const auto& [k, v] : r->values) keys.insert(k);
    std::set<std::string> columns(head.begin() + 2, head.end());
    const std::string total = "time/total_timesteps";  // added for RL stages: the step
    if (!keys.count(total)) columns.erase(total);
    EXPECT_EQ(columns, keys) << stage;
    for (std::size_t i = 0; i < mine.size(); ++i) {
      const auto& row = rows[i + 1];
      ASSERT_EQ(row.size(), head.size());
      EXPECT_EQ(std::stoll(row[0]), mine[i]->step);
      EXPECT_DOUBLE_EQ(std::stod(row[1]), mine[i]->time);
      std::map<std::string, double> want(mine[i]->values.begin(), mine[i]->values.end());
      for (std::size_t c = 2; c < head.size(); ++c) {
        if (!want.count(head[c])) {
          if (head[c] == total && !row[c].empty())
            EXPECT_EQ(row[c], row[0]);
          else
            EXPECT_EQ(row[c], "") << head[c];
          continue;
        }
        EXPECT_TRUE(same(std::stod(row[c]), want[head[c]])) << stage << " " << head[c] << " " << row[c];
      }
    }
  }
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

// A whole run: every sink holds the same records as metrics.jsonl.
TEST(LogSinks, RunWritesCsvAndTensorBoardEqualToTheJsonl) {
  TempDir d;
  const fs::path run = run_spec(d);
  EXPECT_GE(il::read_metrics(run / "metrics.jsonl").size(), 6u);
  expect_sinks_equal_jsonl(run);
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

  // The shared libraries by resolved file name: il_core's versioned file is among them.
  bool core = false;
  for (const auto& l : j["libraries"]) {
    const std::string name = l["name"], path = l["path"];
    EXPECT_NE(name.find(".so"), std::string::npos) << name;
    EXPECT_TRUE(fs::exists(path)) << path;
    core = core || name.rfind("libil_core.so.", 0) == 0;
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
