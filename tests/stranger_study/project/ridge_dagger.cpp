// ridge_dagger: a stranger's DAgger variant without a network. The learner is an affine policy
// (the framework's `linear` plugin: per action, weights then bias, as its parameters()) fitted by
// ridge regression on every expert label so far: first the demonstrations, then each round the
// states the learner itself visits (the expert acting with probability beta, halved per round),
// labelled by the expert. After each round the learner is evaluated on fixed seeds.
#include <cmath>
#include <random>

#include <spdlog/spdlog.h>

#include "il/checkpoint.h"
#include "il/dataset.h"
#include "il/rollout.h"
#include "il/stage.h"

namespace {

// Normal equations of a least-squares fit of y (out values) on z = [s, 1].
struct Normal {
  int64_t in = 0, out = 0;
  std::vector<double> a, b;  // (in+1)^2 and (in+1)*out, row-major
  int64_t rows = 0;
  Normal(int64_t i, int64_t o) : in(i), out(o), a((i + 1) * (i + 1), 0.0), b((i + 1) * o, 0.0) {}
  void add(const float* s, const float* y) {
    const int64_t d = in + 1;
    for (int64_t r = 0; r < d; ++r) {
      const double zr = r < in ? s[r] : 1.0;
      for (int64_t c = 0; c < d; ++c) a[r * d + c] += zr * (c < in ? s[c] : 1.0);
      for (int64_t o = 0; o < out; ++o) b[r * out + o] += zr * y[o];
    }
    ++rows;
  }
  // (A + lambda I) W = B by Gaussian elimination; returns linear's layout: per action, in weights + bias.
  std::vector<double> solve(double lambda) const {
    const int64_t d = in + 1;
    std::vector<double> m = a, w = b;
    for (int64_t i = 0; i < d; ++i) m[i * d + i] += lambda;
    for (int64_t c = 0; c < d; ++c) {
      int64_t piv = c;
      for (int64_t r = c + 1; r < d; ++r)
        if (std::fabs(m[r * d + c]) > std::fabs(m[piv * d + c])) piv = r;
      for (int64_t k = 0; k < d; ++k) std::swap(m[c * d + k], m[piv * d + k]);
      for (int64_t o = 0; o < out; ++o) std::swap(w[c * out + o], w[piv * out + o]);
      for (int64_t r = 0; r < d; ++r) {
        if (r == c || m[c * d + c] == 0) continue;
        const double f = m[r * d + c] / m[c * d + c];
        for (int64_t k = 0; k < d; ++k) m[r * d + k] -= f * m[c * d + k];
        for (int64_t o = 0; o < out; ++o) w[r * out + o] -= f * w[c * out + o];
      }
    }
    std::vector<double> p(static_cast<std::size_t>(d * out));
    for (int64_t o = 0; o < out; ++o)
      for (int64_t r = 0; r < d; ++r) p[o * d + r] = m[r * d + r] == 0 ? 0 : w[r * out + o] / m[r * d + r];
    return p;
  }
};

class RidgeDagger final : public il::Algorithm {
 public:
  void run(il::StageContext& ctx) override {
    const auto& p = ctx.params();
    il::EnvFactory envs = ctx.env_factory();
    const auto& obs = envs.observation_space();
    const auto& act = envs.action_space();
    auto expert = ctx.make_policy("expert", obs, act);
    auto learner = ctx.make_policy("policy", obs, act);
    const std::string part = learner->observation_part();
    const int64_t in = obs.at(part).box.numel(), out = act.dim();
    if (learner->parameters().size() != static_cast<std::size_t>((in + 1) * out))
      throw il::Error(ctx.name() + ": the learner needs an affine parameter vector of " +
                      std::to_string((in + 1) * out) + " values (e.g. the linear plugin)");
    Normal normal(in, out);
    il::Dataset demos = il::Dataset::load(ctx.input_path("dataset"), {part});
    const auto& t = demos.transitions();
    const auto* s = reinterpret_cast<const float*>(t.part(part));
    for (int64_t i = 0; i < t.size(); ++i) normal.add(s + i * in, t.actions() + i * out);
    const double lambda = p.get_float("ridge");
    learner->set_parameters(normal.solve(lambda));

    il::RolloutOptions ro;
    ro.parallel_envs = 4;
    ro.threads = ctx.threads();
    const auto seeds = p.get_seeds("seeds"), eval_seeds = p.get_seeds("eval_seeds");
    const auto per_round = static_cast<std::size_t>(p.get_int("episodes_per_round"));
    std::mt19937_64 rng(il::mix_seed(ctx.seed(), "beta"));
    double beta = p.get_float("beta");
    il::GuardedActions guard;  // the expert's labels, size-checked
    std::vector<float> labels;
    il::RolloutHooks hooks;
    hooks.override_actions = [&](const il::ObservationBatch& b, std::span<float> actions, const std::vector<int64_t>&) {
      auto e = guard.act(*expert, b, static_cast<std::size_t>(out), true);
      labels.assign(e.begin(), e.end());
      for (int64_t i = 0; i < b.size(); ++i)
        if (std::uniform_real_distribution<double>(0, 1)(rng) < beta)
          std::copy_n(e.begin() + i * out, out, actions.begin() + i * out);
    };
    hooks.on_action = [&](int slot, int64_t, int64_t, const il::Observation& o, std::span<const float>) {
      normal.add(o.part<float>(part).data(), labels.data() + static_cast<std::size_t>(slot * out));
    };
    double last = 0;
    for (int64_t round = 1; round <= p.get_int("rounds"); ++round) {
      std::size_t from = static_cast<std::size_t>(round - 1) * per_round;
      if (from + per_round > seeds.size())
        throw il::Error(ctx.name() + ": seeds: " + std::to_string(seeds.size()) + " seeds are too few for " +
                        std::to_string(p.get_int("rounds")) + " rounds of " + std::to_string(per_round));
      std::vector<int64_t> round_seeds(seeds.begin() + static_cast<std::ptrdiff_t>(from),
                                       seeds.begin() + static_cast<std::ptrdiff_t>(from + per_round));
      il::run_episodes(*learner, envs, round_seeds, ro, hooks);
      learner->set_parameters(normal.solve(lambda));
      auto r = il::evaluate_episodes(*learner, envs, eval_seeds, ro);
      last = r.mean_reward;
      ctx.log_metrics(round, {{"eval/mean_reward", r.mean_reward},
                              {"aggregate/labels", static_cast<double>(normal.rows)},
                              {"aggregate/beta", beta}});
      ctx.log().info("{}: round {} beta {:.2f}: {} labels, mean reward {:.2f}", ctx.name(), round, beta, normal.rows,
                     r.mean_reward);
      beta *= 0.5;
    }
    il::save_policy(*learner, ctx.output_path("policy"), obs, act);
    ctx.summary()["labels"] = normal.rows;
    ctx.summary()["final_mean_reward"] = last;
  }
};

void describe(il::Schema& s) {
  s.add_component("env", il::PluginKind::Env, "Environment (default: the experiment's env)");
  s.add_artifact("dataset", "Demonstrations for the first fit ('@demos/dataset')");
  s.add_component("expert", il::PluginKind::Policy, "The expert labelling every visited state");
  s.add_component("policy", il::PluginKind::Policy, "The affine learner").default_plugin("linear");
  s.add_int("rounds", 3, "Aggregation rounds").range(1, 1000);
  s.add_int("episodes_per_round", 3, "Learner-driven episodes per round").range(1, 10000);
  s.add_seeds("seeds", "7000:7100", "Seeds of the rounds' episodes, used in order");
  s.add_seeds("eval_seeds", "9000:9010", "Evaluation seeds after each round");
  s.add_float("beta", 0.5, "Probability that the expert acts in round 1 (halved every round)").range(0, 1);
  s.add_float("ridge", 1e-3, "Ridge penalty").range(0, 1e6);
}

il::PluginObject* create(const il::Params&, const il::CreateContext&) { return new RidgeDagger(); }
const char* const kOutputs[] = {"policy", nullptr};

}  // namespace

IL_PLUGIN(il::PluginKind::Algorithm, "DAgger with a ridge-regression affine learner (a stranger's algorithm)", nullptr,
          describe, create, kOutputs)
