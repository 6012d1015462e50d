// cart_reach: a cart on a rail [-1, 1] pushed by one force towards a randomly placed dock. A
// stranger's env, written only against the installed SDK: its observation part is called
// "kinematics" (not "state"), its action is 1-D and it declares its own episode metrics.
#include <algorithm>
#include <cmath>

#include "il/env.h"

namespace {

// xorshift64*: fully specified, so episodes are the same everywhere.
struct Rng {
  uint64_t s = 1;
  double uniform(double lo, double hi) {
    s ^= s >> 12, s ^= s << 25, s ^= s >> 27;
    return lo + (hi - lo) * static_cast<double>((s * 0x2545F4914F6CDD1Dull) >> 11) * 0x1.0p-53;
  }
};

class CartReach final : public il::Env {
 public:
  explicit CartReach(const il::Params& p) : max_steps_(p.get_int("max_steps")), tolerance_(p.get_float("tolerance")) {
    // [position, velocity, dock position]: one bound per element.
    obs_.parts.push_back({"kinematics", il::Box{{3}, il::DType::Float32, {-1.0f, -3.0f, -1.0f}, {1.0f, 3.0f, 1.0f}}});
    act_.box = il::Box{{1}, il::DType::Float32, {-1.0f}, {1.0f}};
  }
  const il::ObservationSpace& observation_space() const override { return obs_; }
  const il::ActionSpace& action_space() const override { return act_; }

  void reset(std::optional<uint64_t> seed, il::Observation obs, il::Info& info) override {
    if (seed) rng_.s = *seed * 2 + 1;  // never 0
    x_ = rng_.uniform(-0.9, 0.9), dock_ = rng_.uniform(-0.8, 0.8), v_ = 0, t_ = 0;
    info.clear();
    write(obs);
  }

  il::StepResult step(std::span<const float> a, il::Observation obs, il::Info& info) override {
    il::check_action(act_, a, "cart_reach");
    const double u = std::clamp<double>(a[0], -1, 1);
    v_ = 0.9 * v_ + 0.3 * u;
    x_ = std::clamp(x_ + 0.1 * v_, -1.0, 1.0);
    ++t_;
    const double gap = std::fabs(dock_ - x_);
    il::StepResult r;
    r.terminated = gap < tolerance_ && std::fabs(v_) < 0.1;
    r.truncated = !r.terminated && t_ >= max_steps_;
    r.reward = (r.terminated ? 5.0 : 0.0) - gap;
    info.set("docked", r.terminated ? 1.0 : 0.0);
    info.set("gap", gap);
    write(obs);
    return r;
  }

  std::vector<il::EpisodeMetric> episode_metrics() const override {
    return {{"docked", "Docked", il::MetricKind::Rate}, {"gap", "Gap to the dock", il::MetricKind::Mean}};
  }

 private:
  void write(il::Observation& obs) const {
    auto s = obs.part<float>(0);
    s[0] = static_cast<float>(x_), s[1] = static_cast<float>(std::clamp(v_, -3.0, 3.0)),
    s[2] = static_cast<float>(dock_);
  }
  il::ObservationSpace obs_;
  il::ActionSpace act_;
  int64_t max_steps_;
  double tolerance_;
  Rng rng_;
  double x_ = 0, v_ = 0, dock_ = 0;
  int64_t t_ = 0;
};

void describe(il::Schema& s) {
  s.add_int("max_steps", 100, "Episode length limit (truncation)").range(1, 100000);
  s.add_float("tolerance", 0.03, "Distance to the dock that counts as docked (at low speed)").range(1e-4, 1);
}

il::PluginObject* create(const il::Params& p, const il::CreateContext&) { return new CartReach(p); }

const char* kDetails =
    "Observation 'kinematics' (float32, 3): [position, velocity, dock position].\n"
    "Action: force in [-1, 1]. Reward: -gap per step, +5 on docking. Info: docked (0/1), gap.";

}  // namespace

IL_PLUGIN(il::PluginKind::Env, "A cart docking on a rail (a stranger's env)", kDetails, describe, create, nullptr)
