#include "il/rollout.h"

#include <algorithm>
#include <atomic>
#include <exception>
#include <map>
#include <mutex>
#include <optional>

#include "claim.h"
#include "il/stats.h"
#include "il/threadpool.h"

#ifdef _OPENMP
#include <omp.h>
#endif

namespace il {

namespace {

// Steps the env copies between two policy calls. Built with OpenMP, it runs them on the calling
// thread's OpenMP team, the threads libtorch computes on: after each op libtorch's OpenMP workers
// spin for milliseconds, so stepping threads of our own would share the cores with a spinning
// worker while the policy waits (measured on 2 cores: a cnn policy's evaluation ~25 % faster on
// the team, the same episodes). Without OpenMP, an il::ThreadPool. An OpenMP region costs ~3 us
// here against the pool's ~0.5 us, nothing beside a batch of env steps and a policy call.
class Stepper {
 public:
  explicit Stepper(int threads) : threads_(std::max(1, threads)) {
#ifndef _OPENMP
    pool_.emplace(threads_);
#endif
  }
  // fn(i) for i in [0, n); the first exception is rethrown once all are done.
  template <class F>
  void each(int n, F&& fn) {
#ifdef _OPENMP
    if (threads_ > 1 && n > 1) {
      std::exception_ptr error;
      std::mutex mu;
      // Copies claimed from both ends (claim.h), as il::ThreadPool does: a copy is stepped by the
      // same thread from step to step.
      std::atomic<int64_t> word{0};
      const std::atomic<int64_t> count{n};
#pragma omp parallel num_threads(threads_)
      {
        const bool front = omp_get_thread_num() == 0;
        for (int64_t i; (i = detail::claim_index(word, 0, count, front)) >= 0;) {
          try {
            fn(static_cast<int>(i));
          } catch (...) {
            std::lock_guard<std::mutex> lock(mu);
            if (!error) error = std::current_exception();
          }
        }
      }
      if (error) std::rethrow_exception(error);
      return;
    }
    for (int i = 0; i < n; ++i) fn(i);
#else
    pool_->parallel_for(n, [&](int64_t i) { fn(static_cast<int>(i)); });
#endif
  }

 private:
  int threads_;
  std::optional<ThreadPool> pool_;
};

// metrics (when not null): the first env copy's declared episode metrics.
std::vector<EpisodeResult> rollout(Policy& policy, const EnvFactory& factory, const std::vector<int64_t>& seeds,
                                   const RolloutOptions& opt, const RolloutHooks& hooks,
                                   std::vector<EpisodeMetric>* metrics) {
  std::vector<EpisodeResult> results(seeds.size());
  if (seeds.empty()) return results;
  const int slots = static_cast<int>(std::min<std::size_t>(std::max(1, opt.parallel_envs), seeds.size()));
  std::vector<std::shared_ptr<Env>> envs;
  std::vector<std::string> parts = {policy.observation_part()};
  parts.insert(parts.end(), opt.extra_parts.begin(), opt.extra_parts.end());
  for (int i = 0; i < slots; ++i) {
    envs.push_back(factory.make());
    envs.back()->request_parts(parts);
  }
  if (metrics) *metrics = envs[0]->episode_metrics();
  const ActionSpace& as = envs[0]->action_space();
  const auto dim = static_cast<std::size_t>(as.dim());
  ObservationBatch obs(envs[0]->observation_space(), slots);
  obs.space().at(policy.observation_part());  // a clear error if the env lacks the policy's part
  std::vector<float> actions(dim * static_cast<std::size_t>(slots));
  GuardedActions guarded;  // the policy writes here; a wrong action size is an error, not an overrun
  std::vector<Info> infos(static_cast<std::size_t>(slots));
  std::vector<StepResult> outcomes(static_cast<std::size_t>(slots));
  std::vector<int64_t> episode(static_cast<std::size_t>(slots), -1), t(static_cast<std::size_t>(slots), 0);
  std::vector<int64_t> slot_seed(static_cast<std::size_t>(slots), -1);
  std::size_t next = 0;
  Stepper pool(std::min(opt.threads, slots));

  // Slot i runs episodes i, i + slots, ...: a fixed assignment, independent of timing.
  auto start = [&](int s) {
    std::size_t e = next < seeds.size() ? next++ : seeds.size();
    if (e >= seeds.size()) {
      episode[s] = -1;
      return;
    }
    episode[s] = static_cast<int64_t>(e);
    slot_seed[s] = seeds[e];
    t[s] = 0;
    results[e].seed = static_cast<uint64_t>(seeds[e]);
  };
  for (int s = 0; s < slots; ++s) start(s);
  pool.each(slots, [&](int s) {
    if (episode[s] >= 0) envs[s]->reset(static_cast<uint64_t>(slot_seed[s]), obs.at(s), infos[s]);
  });
  policy.seed(static_cast<uint64_t>(seeds[0]));
  for (;;) {
    bool any = std::any_of(episode.begin(), episode.end(), [](int64_t e) { return e >= 0; });
    if (!any) break;
    {
      auto a = guarded.act(policy, obs, dim, opt.deterministic);
      std::copy(a.begin(), a.end(), actions.begin());
    }
    if (hooks.override_actions) hooks.override_actions(obs, actions, slot_seed);
    if (hooks.on_action)
      for (int s = 0; s < slots; ++s)
        if (episode[s] >= 0)
          hooks.on_action(s, slot_seed[s], t[s], obs.at(s), std::span<const float>(&actions[s * dim], dim));
    pool.each(slots, [&](int s) {
      if (episode[s] < 0) return;
      infos[s].clear();
      outcomes[s] =
          envs[s]->step(std::span<const float>(&actions[static_cast<std::size_t>(s) * dim], dim), obs.at(s), infos[s]);
    });
    for (int s = 0; s < slots; ++s) {
      if (episode[s] < 0) continue;
      auto& r = results[static_cast<std::size_t>(episode[s])];
      const StepResult& o = outcomes[s];
      if (hooks.on_outcome) hooks.on_outcome(s, slot_seed[s], t[s], o, infos[s], obs.at(s));
      r.reward += o.reward;
      r.length = ++t[s];
      bool capped = opt.max_steps > 0 && t[s] >= opt.max_steps;
      if (o.terminated || o.truncated || capped) {
        r.terminated = o.terminated;
        r.truncated = o.truncated || (capped && !o.terminated);
        r.final_info = infos[s].items();
        start(s);
        if (episode[s] >= 0) envs[s]->reset(static_cast<uint64_t>(slot_seed[s]), obs.at(s), infos[s]);
      }
    }
  }
  return results;
}

}  // namespace

std::vector<EpisodeResult> run_episodes(Policy& policy, const EnvFactory& factory, const std::vector<int64_t>& seeds,
                                        const RolloutOptions& opt, const RolloutHooks& hooks) {
  return rollout(policy, factory, seeds, opt, hooks, nullptr);
}

EvalResult evaluate_episodes(Policy& policy, const EnvFactory& factory, const std::vector<int64_t>& seeds,
                             const RolloutOptions& opt) {
  std::vector<EpisodeMetric> metrics;
  auto episodes = rollout(policy, factory, seeds, opt, {}, &metrics);
  return make_eval_result(std::move(episodes), std::move(metrics));
}

EvalResult make_eval_result(std::vector<EpisodeResult> episodes, std::vector<EpisodeMetric> metrics) {
  if (episodes.empty()) throw Error("an evaluation needs at least one episode (no seeds were given)");
  EvalResult r;
  std::vector<double> rewards, lengths;
  for (const auto& e : episodes) rewards.push_back(e.reward), lengths.push_back(static_cast<double>(e.length));
  Summary s = summarize(rewards);
  r.mean_reward = s.mean;
  r.std_reward = s.std;
  r.ci95_low = s.ci95_low;
  r.ci95_high = s.ci95_high;
  r.mean_length = summarize(lengths).mean;
  r.episodes = std::move(episodes);
  r.metrics = std::move(metrics);
  return r;
}

}  // namespace il

namespace il {

nlohmann::json eval_result_to_json(const EvalResult& r) {
  using nlohmann::json;
  json eps = json::array();
  std::map<std::string, std::vector<double>> info;
  for (const auto& e : r.episodes) {
    json f = json::object();
    for (const auto& [k, v] : e.final_info) f[k] = v, info[k].push_back(v);
    eps.push_back({{"seed", e.seed},
                   {"reward", e.reward},
                   {"length", e.length},
                   {"terminated", e.terminated},
                   {"truncated", e.truncated},
                   {"info", f}});
  }
  json means = json::object();
  for (const auto& [k, v] : info) means[k] = summarize(v).mean;
  // The env's declared metrics, in its order (an array: a JSON object would sort them). A key
  // absent from every episode's final info is still listed, with episodes 0 and no numbers.
  json declared = json::array();
  for (const auto& m : r.metrics) {
    json d = {{"key", m.key}, {"label", m.label}, {"kind", m.kind == MetricKind::Rate ? "rate" : "mean"}};
    auto it = info.find(m.key);
    d["episodes"] = it == info.end() ? 0 : it->second.size();
    if (it != info.end()) {
      Summary s = summarize(it->second);
      d["mean"] = s.mean, d["std"] = s.std, d["ci95_low"] = s.ci95_low, d["ci95_high"] = s.ci95_high;
    }
    declared.push_back(d);
  }
  return {{"episodes", r.episodes.size()}, {"mean_reward", r.mean_reward}, {"std_reward", r.std_reward},
          {"ci95_low", r.ci95_low},        {"ci95_high", r.ci95_high},     {"mean_length", r.mean_length},
          {"final_info_mean", means},      {"episode_metrics", declared},  {"per_episode", eps}};
}

}  // namespace il
