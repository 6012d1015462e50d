// my_env: a 1-D walk to zero. Replace the dynamics; keep the contract (docs/plugins.md).
#include <cmath>

#include "il/env.h"

namespace {

class MyEnv final : public il::Env {
 public:
  explicit MyEnv(const il::Params& p) : max_steps_(p.get_int("max_steps")) {
    obs_.parts.push_back({"position", il::Box{{1}, il::DType::Float32, {-10.0f}, {10.0f}}});
    act_.box = il::Box{{1}, il::DType::Float32, {-1.0f}, {1.0f}};
  }
  const il::ObservationSpace& observation_space() const override { return obs_; }
  const il::ActionSpace& action_space() const override { return act_; }
  void reset(std::optional<uint64_t> seed, il::Observation obs, il::Info& info) override {
    if (seed) x_ = static_cast<double>(*seed % 11) - 5.0;  // a seed decides the episode
    t_ = 0;
    info.clear();
    obs.part<float>(0)[0] = static_cast<float>(x_);
  }
  il::StepResult step(std::span<const float> a, il::Observation obs, il::Info& info) override {
    il::check_action(act_, a, "my_env");  // size, finiteness: a wrong action is an error
    x_ += a[0];
    il::StepResult r;
    r.reward = -std::fabs(x_);
    r.terminated = std::fabs(x_) < 0.5;
    r.truncated = !r.terminated && ++t_ >= max_steps_;
    info.set("arrived", r.terminated ? 1.0 : 0.0);  // the declared metric, set at every step
    obs.part<float>(0)[0] = static_cast<float>(x_);
    return r;
  }
  std::vector<il::EpisodeMetric> episode_metrics() const override {
    return {{"arrived", "Arrived", il::MetricKind::Rate}};
  }

 private:
  il::ObservationSpace obs_;
  il::ActionSpace act_;
  int64_t max_steps_;
  double x_ = 0;
  int64_t t_ = 0;
};

void describe(il::Schema& s) { s.add_int("max_steps", 50, "Episode length limit (truncation)").range(1, 100000); }
il::PluginObject* create(const il::Params& p, const il::CreateContext&) { return new MyEnv(p); }

}  // namespace

IL_PLUGIN(il::PluginKind::Env, "A 1-D walk to zero (template)", nullptr, describe, create, nullptr)
