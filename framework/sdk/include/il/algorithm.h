// Algorithms and evaluators are the plugins a stage runs. An algorithm reads its inputs
// (artifacts of earlier stages), trains or collects, and writes its declared outputs; an
// evaluator additionally offers evaluate() so algorithms (e.g. DAgger) can call it per round.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "il/env.h"
#include "il/plugin.h"

namespace il {

class StageContext;
class Policy;
class EnvFactory;

class Algorithm : public PluginObject {
 public:
  virtual void run(StageContext& ctx) = 0;
};

struct EpisodeResult {
  uint64_t seed = 0;
  double reward = 0;
  int64_t length = 0;
  bool terminated = false, truncated = false;
  std::vector<std::pair<std::string, double>> final_info;  // the env's info at the last step
};

struct EvalResult {
  std::vector<EpisodeResult> episodes;
  double mean_reward = 0, std_reward = 0, ci95_low = 0, ci95_high = 0;
  double mean_length = 0;
  std::vector<EpisodeMetric> metrics;  // what the env declares (summarised by eval_result_to_json)
};

class Evaluator : public Algorithm {
 public:
  virtual EvalResult evaluate(Policy& policy, const EnvFactory& envs, const std::vector<int64_t>& seeds,
                              StageContext* ctx) = 0;
};

}  // namespace il
