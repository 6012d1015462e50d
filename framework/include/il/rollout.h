// Rolling a policy out for whole episodes on several environment copies at once: the policy acts
// on a batch (one row per copy), the copies step in parallel, and each seed is one episode.
// Which copy runs which seed is fixed by the seed order, so results do not depend on threads.
#pragma once
#include <functional>
#include <nlohmann/json.hpp>
#include <vector>

#include "il/algorithm.h"
#include "il/env.h"
#include "il/policy.h"
#include "il/stage.h"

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

std::vector<EpisodeResult> run_episodes(Policy& policy, const EnvFactory& envs, const std::vector<int64_t>& seeds,
                                        const RolloutOptions& options, const RolloutHooks& hooks = {});

// Evaluation statistics over episodes (mean, std, 95 % CI, mean length).
EvalResult make_eval_result(std::vector<EpisodeResult> episodes);
// The evaluation record written by the evaluator and `runner evaluate`: summary figures, the
// mean of each final-info key (final_info_mean), lap_rate (mean of info 'lap_finished' when the
// env reports it) and per_episode (seed, reward, length, terminated, truncated, tiles, info).
nlohmann::json eval_result_to_json(const EvalResult& r);

}  // namespace il
