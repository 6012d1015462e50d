// my_algorithm: a stage that rolls a policy out and reports its return. Replace run() with your
// algorithm; keep the declared output, the metrics and the summary.
#include "il/checkpoint.h"
#include "il/rollout.h"
#include "il/stage.h"

namespace {

class MyAlgorithm final : public il::Algorithm {
 public:
  void run(il::StageContext& ctx) override {
    il::EnvFactory envs = ctx.env_factory();  // the experiment's env unless the stage sets `env`
    auto policy = ctx.policy_or_checkpoint("policy", "checkpoint", envs);
    il::RolloutOptions ro;
    ro.threads = ctx.threads();
    auto r = il::evaluate_episodes(*policy, envs, ctx.params().get_seeds("seeds"), ro);
    ctx.log_metrics(0, {{"eval/mean_reward", r.mean_reward}});  // SB3's key names where one exists
    ctx.summary()["mean_reward"] = r.mean_reward;               // what reports and sweeps read
    il::save_policy(*policy, ctx.output_path("policy"), envs.observation_space(), envs.action_space());
  }
};

void describe(il::Schema& s) {
  s.add_component("env", il::PluginKind::Env, "Environment (default: the experiment's env)");
  s.add_component("policy", il::PluginKind::Policy, "The policy, as a plugin").optional();
  s.add_artifact("checkpoint", "The policy, saved ('@stage/policy' or a path)").optional();
  s.add_seeds("seeds", "0:10", "One episode per seed");
}
void validate(const il::Params& p) { il::require_one_of(p, "policy", "checkpoint"); }
il::PluginObject* create(const il::Params&, const il::CreateContext&) { return new MyAlgorithm(); }
const char* const kOutputs[] = {"policy", nullptr};  // later stages read it as @stage/policy

}  // namespace

IL_PLUGIN_V(il::PluginKind::Algorithm, "Rolls a policy out and saves it (template)", nullptr, describe, create,
            kOutputs, validate)
