// What a report reads from a run directory: the stages, their metrics and summaries, the
// evaluations with the roles the spec declares (`compare:`). Generic: no plugin, stage or env is
// known by name; report plugins (il/report/page.h) find what they draw in here.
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
  std::string title;         // the role's title (a report plugin's, else the role) or, undeclared, the stage
  std::string label;         // the title, with " (POLICY)" for a role whose evaluated policy is named
  std::string policy_name;   // the evaluated policy's plugin ("" when unknown)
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
  std::map<std::string, std::string> roles;  // stage -> role, from the spec's `compare:`
  std::vector<EvalInfo> evals;               // the declared roles in their `compare:` order, then the others
  std::vector<std::string> notes;

  const EvalInfo* eval(const std::string& role) const {
    for (const auto& e : evals)
      if (e.role == role) return &e;
    return nullptr;
  }
  std::optional<double> stage_number(const std::string& stage, const std::string& key) const;
  // Whether `stage` logged the metric `key`; the first stage (in run order) that did ("" : none).
  bool logged(const std::string& stage, const std::string& key) const;
  std::string first_stage_logging(const std::string& key) const;
};

// Titles the roles: `title(role)` ("" : the role as written); sets each evaluation's title and label.
template <class TitleFn>
void title_roles(RunData& run, TitleFn title) {
  for (auto& e : run.evals) {
    if (e.role.empty()) continue;
    std::string t = title(e.role);
    e.title = t.empty() ? e.role : t;
    e.label = e.title + (e.policy_name.empty() ? std::string() : " (" + e.policy_name + ")");
  }
}

// Reads and checks a run directory; throws il::Error naming the file when metrics.jsonl or
// summary.json is missing or malformed.
RunData load_run(const fs::path& dir);

}  // namespace il::report
