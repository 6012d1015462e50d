// runner evaluate --policy POLICY --env ENV --seeds A:B: one deterministic episode per seed,
// one JSON object on stdout (il::eval_result_to_json: mean_reward, std_reward, ci95, episodes,
// the env's episode_metrics, per_episode).
#include <iostream>

#include "commands.h"
#include "il/checkpoint.h"
#include "il/files.h"
#include "il/registry.h"
#include "il/rollout.h"
#include "il/spec.h"
#include "il/threadpool.h"

using namespace il;

namespace {

struct EvaluateArgs {
  std::string policy, env, seeds = "1000000:1000050";
  std::vector<std::string> policy_params, env_params;
  int parallel = 8, threads = 0;
  bool stochastic = false;
} g_args;

ComponentSpec component(const std::string& name, const std::vector<std::string>& kv, PluginKind kind,
                        PluginRegistry& reg, const std::string& what) {
  std::string yaml = "plugin: \"" + name + "\"\n";
  for (const auto& p : kv) {
    auto eq = p.find('=');
    if (eq == std::string::npos || eq == 0) throw Error(what + " parameter '" + p + "': expected KEY=VALUE");
    yaml += p.substr(0, eq) + ": " + p.substr(eq + 1) + "\n";
  }
  auto c = component_from_yaml(yaml, kind, "command line (" + what + ")", reg);
  c.key_path = what;
  return c;
}

}  // namespace

void setup_evaluate(CLI::App& cmd) {
  auto* c = &cmd;
  auto& a = g_args;
  c->add_option("--policy", a.policy, "A policy checkpoint directory, or a policy plugin name")->required();
  c->add_option("--env", a.env, "Environment plugin")->required();
  c->add_option("--seeds", a.seeds, "Seeds A:B (half-open range) or a single seed")->capture_default_str();
  c->add_option("--env-param", a.env_params, "Environment parameter KEY=VALUE (repeatable)");
  c->add_option("--policy-param", a.policy_params, "Policy plugin parameter KEY=VALUE (repeatable)");
  c->add_option("--parallel", a.parallel, "Environment copies stepped together")->capture_default_str();
  c->add_option("--threads", a.threads, "Threads stepping them and running a torch policy (0: all cores)");
  c->add_flag("--stochastic", a.stochastic, "Sample actions instead of the mean");
}

int run_evaluate(const RunnerContext& context) {
  const EvaluateArgs& a = g_args;
  PluginRegistry reg = context.registry();
  EnvFactory envs(reg, component(a.env, a.env_params, PluginKind::Env, reg, "env"));
  const int threads = a.threads > 0 ? a.threads : hardware_threads();
  // As a run's evaluation stage with `threads: N`: its torch policies run with N threads, so the
  // numbers equal that stage's.
  begin_compute_scope(threads);
  std::shared_ptr<Policy> policy;
  if (is_policy_checkpoint(a.policy)) {
    if (!a.policy_params.empty()) throw Error("--policy-param applies to policy plugins, not to checkpoints");
    policy = load_policy(a.policy, reg);
  } else {
    if (entry_exists(a.policy)) load_policy(a.policy, reg);  // throws: says why it is not a checkpoint
    CreateContext ctx{&envs.observation_space(), &envs.action_space()};
    policy = reg.create_as<Policy>(component(a.policy, a.policy_params, PluginKind::Policy, reg, "policy"), ctx);
  }
  std::vector<int64_t> seeds;
  try {
    seeds = parse_seeds(a.seeds);
  } catch (const Error& e) {
    throw Error(std::string("--seeds: ") + e.what() + " (expected A:B or a single seed)");
  }
  RolloutOptions ro;
  ro.parallel_envs = a.parallel;
  ro.threads = threads;
  ro.deterministic = !a.stochastic;
  auto result = evaluate_episodes(*policy, envs, seeds, ro);
  auto j = eval_result_to_json(result);
  j["policy"] = a.policy;
  j["env"] = a.env;
  std::cout << j.dump() << "\n";
  return 0;
}
