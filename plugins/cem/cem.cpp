// cem: the cross-entropy method (Rubinstein 1999; Szita & Lorincz 2006 for policies). Samples a
// population of parameter vectors from a diagonal Gaussian, keeps the elite fraction by return,
// refits the Gaussian. A real but tiny trainer that proves the algorithm interface end to end:
// env + policy components in, a policy checkpoint out, metrics per iteration.
#include <spdlog/spdlog.h>
#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>

#include "il/algorithm.h"
#include "il/checkpoint.h"
#include "il/env.h"
#include "il/policy.h"
#include "il/progress.h"
#include "il/rollout.h"
#include "il/stage.h"
#include "il/stats.h"
#include "il/threadpool.h"

namespace {

// The options, each declared once (il::declare_fields): name, default, doc and range together.
struct CemArgs {
  int64_t iterations = 20;
  int64_t population = 32;
  double elite_frac = 0.2;
  int64_t episodes = 4;
  double init_std = 0.5;
  double extra_std = 0.01;
  template <class F>
  void fields(F& f) {
    f("iterations", iterations, "CEM iterations").range(1, 100000);
    f("population", population, "Candidates per iteration").range(2, 100000);
    f("elite_frac", elite_frac, "Fraction of candidates kept to refit the distribution").range(0.01, 1);
    f("episodes", episodes, "Episodes per candidate").range(1, 1000);
    f("init_std", init_std, "Initial standard deviation of every parameter").range(0, 100);
    f("extra_std", extra_std, "Noise added to the refit std (keeps exploring)").range(0, 100);
  }
};

class Cem final : public il::Algorithm {
 public:
  void run(il::StageContext& ctx) override {
    const auto a = il::read_fields<CemArgs>(ctx.params());
    const int64_t iters = a.iterations, pop = a.population, episodes = a.episodes;
    const int64_t n_elite = std::max<int64_t>(1, std::llround(a.elite_frac * static_cast<double>(pop)));
    const double extra_std = a.extra_std;
    il::EnvFactory envs = ctx.env_factory();
    auto make = [&] { return ctx.make_policy("policy", envs.observation_space(), envs.action_space()); };
    auto policy = make();
    std::vector<double> mean = policy->parameters();
    if (mean.empty()) throw il::Error("cem: policy '" + policy->component().plugin + "' has no flat parameter vector");
    std::vector<double> stdv(mean.size(), a.init_std);
    std::mt19937_64 rng(ctx.seed());
    std::normal_distribution<double> normal(0.0, 1.0);
    const int threads = std::max(1, std::min<int>(ctx.threads(), static_cast<int>(pop)));
    std::vector<std::shared_ptr<il::Policy>> workers;
    for (int i = 0; i < threads; ++i) workers.push_back(make());
    il::ThreadPool pool(threads);
    il::Progress progress(ctx.name(), iters, "iterations");
    for (int64_t it = 0; it < iters && !il::StageContext::stop_requested(); ++it) {
      std::vector<std::vector<double>> cand(static_cast<std::size_t>(pop), mean);
      for (auto& c : cand)
        for (std::size_t k = 0; k < c.size(); ++k) c[k] += stdv[k] * normal(rng);
      // Every candidate of an iteration is scored on the same seeds (common random numbers).
      std::vector<int64_t> seeds;
      for (int64_t e = 0; e < episodes; ++e)
        seeds.push_back(static_cast<int64_t>(il::mix_seed(ctx.seed(), "cem") % 1000000) + it * episodes + e);
      std::vector<double> score(static_cast<std::size_t>(pop));
      std::vector<int> slot_of(static_cast<std::size_t>(pop));
      // Candidates are split across workers by index: worker w scores w, w + threads, ...
      pool.parallel_for(threads, [&](int64_t w) {
        for (int64_t c = w; c < pop; c += threads) {
          workers[w]->set_parameters(cand[c]);
          il::RolloutOptions ro;
          ro.parallel_envs = static_cast<int>(episodes);
          auto res = il::run_episodes(*workers[w], envs, seeds, ro);
          double sum = 0;
          for (const auto& r : res) sum += r.reward;
          score[c] = sum / static_cast<double>(res.size());
        }
      });
      std::vector<std::size_t> order(cand.size());
      std::iota(order.begin(), order.end(), 0);
      std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return score[a] > score[b]; });
      for (std::size_t k = 0; k < mean.size(); ++k) {
        double m = 0, v = 0;
        for (int64_t e = 0; e < n_elite; ++e) m += cand[order[e]][k];
        m /= static_cast<double>(n_elite);
        for (int64_t e = 0; e < n_elite; ++e) v += (cand[order[e]][k] - m) * (cand[order[e]][k] - m);
        mean[k] = m;
        stdv[k] = std::sqrt(v / static_cast<double>(n_elite)) + extra_std;
      }
      auto s = il::summarize(score);
      double avg_std = std::accumulate(stdv.begin(), stdv.end(), 0.0) / static_cast<double>(stdv.size());
      ctx.log_metrics(it, {{"train/mean_return", s.mean},
                           {"train/best_return", score[order[0]]},
                           {"train/elite_return", score[order[n_elite - 1]]},
                           {"train/std", avg_std}});
      ctx.summary()["final_mean_return"] = s.mean;
      ctx.summary()["iterations"] = it + 1;
      progress.update(it + 1);
    }
    progress.finish();
    policy->set_parameters(mean);
    il::save_policy(*policy, ctx.output_path("policy"), envs.observation_space(), envs.action_space());
  }
};

void describe(il::Schema& s) {
  s.add_component("env", il::PluginKind::Env, "Environment to train on (default: the experiment's env)");
  s.add_component("policy", il::PluginKind::Policy, "Policy with a flat parameter vector").default_plugin("linear");
  il::declare_fields<CemArgs>(s);
}

il::PluginObject* create(const il::Params&, const il::CreateContext&) { return new Cem(); }
const char* const kOutputs[] = {"policy", nullptr};

}  // namespace

IL_PLUGIN(il::PluginKind::Algorithm, "Cross-entropy method over a policy's flat parameters (example trainer)", nullptr,
          describe, create, kOutputs)
