// The environment interface, Gymnasium's contract:
//   reset(seed) -> obs, info;  step(action) -> obs, reward, terminated, truncated, info.
// Observations are written into a caller-owned slot (see observation.h) so stepping allocates
// nothing. Environments know nothing about threads; VecEnv runs many copies.
#pragma once
#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "il/observation.h"
#include "il/plugin.h"

namespace il {

// Step/reset info: a small flat map of numbers (booleans as 0/1), reused between steps.
class Info {
 public:
  void clear() { items_.clear(); }
  void set(const std::string& key, double v);
  std::optional<double> get(const std::string& key) const;
  const std::vector<std::pair<std::string, double>>& items() const { return items_; }

 private:
  std::vector<std::pair<std::string, double>> items_;
};

struct StepResult {
  double reward = 0;
  bool terminated = false;
  bool truncated = false;
};

// An episode metric an env declares: a key of the info at the episode's end (e.g. CarRacing's
// "tiles_visited") that evaluations summarise and reports show as a column, so the framework
// needs to know no env's info keys. Rate: a 0/1 flag, shown as a percentage; Mean: a number.
enum class MetricKind { Mean, Rate };
struct EpisodeMetric {
  std::string key;    // the final-info key
  std::string label;  // the column title, e.g. "Tiles visited"
  MetricKind kind = MetricKind::Mean;
};

class Env : public PluginObject {
 public:
  virtual const ObservationSpace& observation_space() const = 0;
  virtual const ActionSpace& action_space() const = 0;
  // Which observation parts anybody reads; an env may skip producing the others (e.g. rendering
  // pixels for a state-only policy). Unrequested parts hold unspecified data. Default: all.
  virtual void request_parts(const std::vector<std::string>& parts) { (void)parts; }
  // seed: re-seed the env's generator (Gymnasium's reset(seed=s)); nullopt continues the stream.
  virtual void reset(std::optional<uint64_t> seed, Observation obs, Info& info) = 0;
  // Invalid actions (wrong size, NaN, out-of-range discrete index) throw il::Error.
  virtual StepResult step(std::span<const float> action, Observation obs, Info& info) = 0;
  // A human view (RGB, row-major) for videos; returns false if the env has none.
  virtual bool render(std::vector<uint8_t>& rgb, int& width, int& height) {
    (void)rgb, (void)width, (void)height;
    return false;
  }
  // Optional data for `runner trace`, as the text of a JSON object. what = "episode": what the
  // last reset decided (e.g. the track; written to track.json); what = "step": the env's internal
  // state after the last reset/step (merged into each trajectory.json step). Default: "{}".
  virtual std::string trace_json(const char* what) const {
    (void)what;
    return "{}";
  }
  // The final-info keys worth reporting per evaluation (see EpisodeMetric). Default: none.
  virtual std::vector<EpisodeMetric> episode_metrics() const { return {}; }
  // The env's typical actions, for `runner bench --actions drive`: a box (one low/high per action
  // element, or one broadcast) that continuous actions are drawn uniformly from, e.g. CarRacing's
  // gas 0.5-1 and light braking, so that a benchmark drives instead of idling. Default: none (the
  // bench then draws from the action space, as with --actions uniform).
  virtual std::optional<Box> typical_action_box() const { return std::nullopt; }
  // Seconds this copy has spent so far in named phases of its work (e.g. "physics", "render"),
  // for the per-step time split of `runner bench` (which reports the rest as "other"). Default:
  // none (the bench reports the total only).
  virtual std::vector<std::pair<std::string, double>> phase_seconds() const { return {}; }
};

// Checks an action against a space (size, finiteness, discrete range); throws il::Error.
void check_action(const ActionSpace& space, std::span<const float> action, const std::string& env_name);

}  // namespace il
