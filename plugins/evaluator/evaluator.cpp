// evaluator: N episodes of a policy on evaluation seeds, deterministic actions by default.
// Reports per-episode reward, length and the env's final info, the episode metrics the env
// declares (Env::episode_metrics, e.g. CarRacing's tiles visited and lap completion) and mean,
// std and a Student-t 95 % confidence interval of the mean. The same
// evaluator scores experts, BC and DAgger, so their numbers are comparable.
#include <spdlog/spdlog.h>
#include <chrono>
#include <nlohmann/json.hpp>

#include "il/algorithm.h"
#include "il/checkpoint.h"
#include "il/files.h"
#include "il/policy.h"
#include "il/rollout.h"
#include "il/stage.h"
#include "il/stats.h"

namespace {

using nlohmann::json;

// The options, each declared once (il::declare_fields): name, default, doc and range together.
struct EvaluatorArgs {
  bool deterministic = true;
  int64_t parallel_envs = 8;
  template <class F>
  void fields(F& f) {
    f("deterministic", deterministic, "Mean/greedy actions (false: sample)");
    f("parallel_envs", parallel_envs, "Environment copies stepped together (batched policy calls)").range(1, 1024);
  }
};

class Evaluator final : public il::Evaluator {
 public:
  explicit Evaluator(const il::Params& p) : args_(il::read_fields<EvaluatorArgs>(p)) {}

  il::EvalResult evaluate(il::Policy& policy, const il::EnvFactory& envs, const std::vector<int64_t>& seeds,
                          il::StageContext* ctx) override {
    il::RolloutOptions ro;
    ro.parallel_envs = static_cast<int>(args_.parallel_envs);
    ro.threads = ctx ? ctx->threads() : 1;
    ro.deterministic = args_.deterministic;
    return il::evaluate_episodes(policy, envs, seeds, ro);
  }

  void run(il::StageContext& ctx) override {
    const auto& p = ctx.params();
    il::EnvFactory envs = ctx.env_factory();
    auto policy = ctx.policy_or_checkpoint("policy", "checkpoint", envs);
    auto seeds = p.get_seeds("seeds");
    auto t0 = std::chrono::steady_clock::now();
    auto r = evaluate(*policy, envs, seeds, &ctx);
    const double eval_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    json j = il::eval_result_to_json(r);
    j["policy"] = policy->component().plugin;
    j["checkpoint"] = p.has("checkpoint") ? ctx.input_path("checkpoint").string() : "";
    il::write_file_atomic(ctx.output_path("eval", "eval.json"), j.dump(2) + "\n");
    il::MetricList m = {{"eval/mean_reward", r.mean_reward},
                        {"eval/std_reward", r.std_reward},
                        {"eval/ci95_low", r.ci95_low},
                        {"eval/ci95_high", r.ci95_high},
                        {"eval/mean_ep_length", r.mean_length}};
    for (const auto& [k, v] : j["final_info_mean"].items()) m.emplace_back("eval/" + k, v.get<double>());
    ctx.log_metrics(0, m);
    for (const auto& [key, value] : j.items())
      if (key != "per_episode") ctx.summary()[key] = value;
    ctx.summary()["time_split"] = {{"evaluation", eval_s}};  // docs/plugins.md
    ctx.log().info("{}: mean reward {:.2f} +/- {:.2f} (95% CI [{:.2f}, {:.2f}]) over {} episodes", ctx.name(),
                   r.mean_reward, r.std_reward, r.ci95_low, r.ci95_high, r.episodes.size());
  }

 private:
  EvaluatorArgs args_;
};

void describe(il::Schema& s) {
  s.add_component("env", il::PluginKind::Env, "Environment (default: the experiment's env)");
  s.add_component("policy", il::PluginKind::Policy, "A policy plugin to evaluate (e.g. a scripted controller)")
      .optional();
  s.add_artifact("checkpoint", "A policy checkpoint to evaluate: '@stage/policy' or a path").optional();
  s.add_seeds("seeds", "1000000:1000050", "Evaluation seeds, one episode each; keep them disjoint from training seeds");
  il::declare_fields<EvaluatorArgs>(s);
}

void validate(const il::Params& p) {
  il::require_one_of(p, "policy", "checkpoint");
  if (p.get_seeds("seeds").empty())
    throw il::Error("seeds: expected at least one evaluation seed (an empty list would report a mean of nothing)");
}

il::PluginObject* create(const il::Params& p, const il::CreateContext&) { return new Evaluator(p); }
const char* const kOutputs[] = {"eval", nullptr};

}  // namespace

IL_PLUGIN_V(il::PluginKind::Evaluator, "Evaluates a policy over seeded episodes: mean, std, 95% CI", nullptr, describe,
            create, kOutputs, validate)
