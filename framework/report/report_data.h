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

// One episode metric of an evaluation, as the env declared it (eval.json "episode_metrics").
struct MetricValue {
  std::string key, label;
  bool rate = false;           // a 0/1 flag: shown as a percentage
  std::optional<double> mean;  // absent: no episode reported the key
};

// One evaluation stage of a run.
struct EvalInfo {
  std::string stage;
  std::string role;          // as declared by the spec's `compare: {role: stage}`; "" when undeclared
  std::string label;         // the role's title (role_label) or, undeclared, the stage name
  std::string method;        // the plugin of the stage that trained the policy, or "scripted (POLICY)"
  std::string source_stage;  // the stage that trained the evaluated policy ("" : a plugin policy)
  double mean = 0, std = 0, ci_lo = 0, ci_hi = 0;
  int64_t episodes = 0;
  std::optional<double> mean_length, labels, wall;
  std::vector<MetricValue> metrics;  // the env's declared episode metrics
  std::vector<double> rewards;       // per episode (eval.json)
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
  // Stages found by what they wrote ("" : none): train/approx_kl metrics (the PPO grid),
  // val/loss (the BC loss), dagger/round (the DAgger curve), a samples.png (sample frames).
  std::string ppo, bc, dagger, collect;
  std::map<std::string, std::string> roles;  // stage -> role, from the spec's `compare:`
  std::optional<double> target_kl;
  std::vector<EvalInfo> evals;  // the declared roles in their `compare:` order, then the others
  std::vector<std::string> notes;

  const EvalInfo* eval(const std::string& role) const {
    for (const auto& e : evals)
      if (e.role == role) return &e;
    return nullptr;
  }
  std::optional<double> stage_number(const std::string& stage, const std::string& key) const;
};

// The title of a role in tables and plots: the study's roles by their usual spelling ("expert" ->
// "Expert", "bc" -> "BC", "dagger" -> "DAgger"), any other role as written.
std::string role_label(const std::string& role);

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
