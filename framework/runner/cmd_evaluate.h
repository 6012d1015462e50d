// runner evaluate --policy POLICY --env ENV --seeds A:B: one deterministic episode per seed,
// one JSON object on stdout (il::eval_result_to_json: mean_reward, std_reward, ci95, episodes,
// the env's episode_metrics, per_episode).
#pragma once
#include <CLI/CLI.hpp>
#include <string>
#include <vector>

namespace il {
class PluginRegistry;
}

struct EvaluateArgs {
  std::string policy, env, seeds = "1000000:1000050";
  std::vector<std::string> policy_params, env_params;
  int parallel = 8, threads = 0;
  bool stochastic = false;
};

CLI::App* add_evaluate_command(CLI::App& app, EvaluateArgs& args);
int run_evaluate(const EvaluateArgs& args, il::PluginRegistry& registry);
