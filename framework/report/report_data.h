// Internal to the report library: what a report reads from a run directory.
#pragma once
#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "il/metrics.h"
#include "il/report.h"

namespace il::report {

namespace fs = std::filesystem;
using nlohmann::json;

// One evaluator stage of a run.
struct EvalInfo {
  std::string stage;
  std::string role;   // "expert", "bc", "dagger" or "other"
  std::string label;  // "Expert", "BC", "DAgger" or the stage name
  std::string method;
  std::string source_stage;  // the stage that trained the evaluated policy ("" : a plugin policy)
  double mean = 0, std = 0, ci_lo = 0, ci_hi = 0;
  int64_t episodes = 0;
  std::optional<double> tiles, lap_rate, labels, wall;
  std::vector<double> rewards;  // per episode (eval.json)
  std::vector<int64_t> seeds;
  fs::path eval_json;   // empty when absent
  fs::path checkpoint;  // the evaluated checkpoint (absolute), empty for a plugin policy
  YAML::Node policy;    // the evaluated policy component (when not a checkpoint)
  YAML::Node env;       // the env the stage evaluated on
};

struct RunData {
  fs::path dir;
  json summary, state;
  YAML::Node spec;  // null when spec.yaml is absent or unreadable
  std::vector<MetricRecord> metrics;
  std::vector<std::string> stages;  // in run order when known
  std::map<std::string, std::string> plugin;
  std::string ppo, bc, dagger, collect;  // detected stage names ("" : none)
  std::optional<double> target_kl;
  std::vector<EvalInfo> evals;  // expert, bc, dagger, then others
  std::vector<std::string> notes;

  const EvalInfo* eval(const std::string& role) const {
    for (const auto& e : evals)
      if (e.role == role) return &e;
    return nullptr;
  }
  std::optional<double> stage_number(const std::string& stage, const std::string& key) const;
};

// Reads and checks a run directory; throws il::Error naming the file when metrics.jsonl or
// summary.json is missing or malformed.
RunData load_run(const fs::path& dir);

// The video (video.cpp): expert | BC | DAgger side by side, and its poster frame.
struct VideoOutcome {
  std::string error;      // "" : written, else why there is no video
  std::string codec;      // the sample entry in the file: "avc1" (H.264) or "mp4v" (MPEG-4 Part 2)
  std::string note;       // why the video is not H.264 ("" when it is)
  bool fallback = false;  // H.264 was asked for but its encoder is missing
};
VideoOutcome write_video(const RunData& run, const ReportOptions& options, const fs::path& mp4, const fs::path& poster);

}  // namespace il::report
