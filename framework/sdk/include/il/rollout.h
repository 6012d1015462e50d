// Rolling a policy out for whole episodes on several environment copies at once: the policy acts
// on a batch (one row per copy), the copies step in parallel, and each seed is one episode.
// Which copy runs which seed is fixed by the seed order, so results do not depend on threads.
#pragma once
#include <functional>
#include <nlohmann/json.hpp>
#include <span>
#include <vector>

#include "il/algorithm.h"
#include "il/env.h"
#include "il/factory.h"
#include "il/policy.h"

namespace il {

struct RolloutOptions {
  int parallel_envs = 8;                 // environment copies stepped together
  int threads = 1;                       // threads stepping them
  bool deterministic = true;             // mean/greedy actions
  int64_t max_steps = 0;                 // cap per episode (0: the env's own limit)
  std::vector<std::string> extra_parts;  // observation parts to produce besides the policy's
};

struct RolloutHooks {
  // Before a copy steps: the observation the action was chosen from, and the action.
  std::function<void(int slot, int64_t seed, int64_t t, const Observation& obs, std::span<const float> action)>
      on_action;
  // After the step: its outcome and the observation it led to (the final one if the episode ended).
  std::function<void(int slot, int64_t seed, int64_t t, const StepResult& r, const Info& info, const Observation& next)>
      on_outcome;
  // Chooses the action for slots instead of the policy (e.g. DAgger's expert/learner mixture);
  // called with the batch after the policy has written its actions.
  std::function<void(const ObservationBatch& obs, std::span<float> actions, const std::vector<int64_t>& seeds)>
      override_actions;
};

// Calls policy.act for a batch and checks that it wrote exactly obs.size() * dim actions: the
// policy writes into a buffer with a guard zone behind those values, so one that writes more
// (e.g. a 2-D controller in a 1-D env) or fewer is an il::Error naming it and the sizes, never an
// out-of-bounds write. Reused between calls, so stepping allocates nothing.
class GuardedActions {
 public:
  // The n * dim actions the policy wrote (valid until the next call).
  std::span<float> act(Policy& policy, const ObservationBatch& obs, std::size_t dim, bool deterministic);

 private:
  std::vector<float> buf_;
};

std::vector<EpisodeResult> run_episodes(Policy& policy, const EnvFactory& envs, const std::vector<int64_t>& seeds,
                                        const RolloutOptions& options, const RolloutHooks& hooks = {});

// Evaluation statistics over episodes (mean, std, 95 % CI, mean length); `metrics`: the env's
// declared episode metrics (Env::episode_metrics), summarised by eval_result_to_json.
EvalResult make_eval_result(std::vector<EpisodeResult> episodes, std::vector<EpisodeMetric> metrics = {});
// run_episodes + make_eval_result with the env's declared episode metrics.
EvalResult evaluate_episodes(Policy& policy, const EnvFactory& envs, const std::vector<int64_t>& seeds,
                             const RolloutOptions& options);
// The evaluation record written by the evaluator and `runner evaluate`: summary figures
// (episodes, mean_reward, std_reward, ci95_low, ci95_high, mean_length), final_info_mean (the
// mean of each final-info key), episode_metrics (one entry per metric the env declares, in its
// order: key, label, kind "mean" or "rate", mean, std, ci95_low, ci95_high, episodes) and
// per_episode (seed, reward, length, terminated, truncated, info).
nlohmann::json eval_result_to_json(const EvalResult& r);

}  // namespace il
