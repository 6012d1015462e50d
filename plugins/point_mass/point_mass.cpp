// point_mass: the framework's example environment. A point mass on the square [-1, 1]^2 is
// pushed by a 2-D force towards a goal; tiny and deterministic, it exercises every part of the
// Env interface (spaces, seeding, termination, truncation, info) in microseconds per episode.
#include <algorithm>
#include <cmath>

#include "il/env.h"

namespace {

// SplitMix64: a tiny generator whose output is fully specified, so episodes are identical on
// every platform (std::uniform_real_distribution is not).
struct SplitMix64 {
  uint64_t s = 0;
  uint64_t next() {
    uint64_t z = (s += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  double uniform(double lo, double hi) { return lo + (hi - lo) * static_cast<double>(next() >> 11) * 0x1.0p-53; }
};

// The options, each declared once (il::declare_fields): name, default, doc and range together.
struct PointMassArgs {
  int64_t max_steps = 200;
  double dt = 0.1;
  double damping = 0.5;
  double goal_radius = 0.05;
  double action_cost = 0.01;
  template <class F>
  void fields(F& f) {
    f("max_steps", max_steps, "Episode length limit (truncation)").range(1, 100000);
    f("dt", dt, "Integration time step (s)").range(1e-4, 1);
    f("damping", damping, "Velocity damping coefficient").range(0, 100);
    f("goal_radius", goal_radius, "Distance at which the goal counts as reached (terminates, +10)").range(1e-4, 2);
    f("action_cost", action_cost, "Penalty per unit squared force").range(0, 100);
  }
};

class PointMass final : public il::Env {
 public:
  explicit PointMass(const il::Params& p) : PointMass(il::read_fields<PointMassArgs>(p)) {}
  explicit PointMass(const PointMassArgs& a)
      : max_steps_(a.max_steps),
        dt_(a.dt),
        damping_(a.damping),
        goal_radius_(a.goal_radius),
        action_cost_(a.action_cost) {
    obs_.parts.push_back({"state", il::Box{{6}, il::DType::Float32, {-4.0f}, {4.0f}}});
    act_.box = il::Box{{2}, il::DType::Float32, {-1.0f}, {1.0f}};
    rng_.s = 0x5eed;
  }
  const il::ObservationSpace& observation_space() const override { return obs_; }
  const il::ActionSpace& action_space() const override { return act_; }

  void reset(std::optional<uint64_t> seed, il::Observation obs, il::Info& info) override {
    if (seed) rng_.s = *seed;
    x_ = rng_.uniform(-0.9, 0.9), y_ = rng_.uniform(-0.9, 0.9);
    gx_ = rng_.uniform(-0.9, 0.9), gy_ = rng_.uniform(-0.9, 0.9);
    vx_ = vy_ = 0;
    t_ = 0;
    info.clear();
    write(obs);
  }

  il::StepResult step(std::span<const float> a, il::Observation obs, il::Info& info) override {
    il::check_action(act_, a, "point_mass");
    double ax = std::clamp<double>(a[0], -1, 1), ay = std::clamp<double>(a[1], -1, 1);
    vx_ += dt_ * (ax - damping_ * vx_);
    vy_ += dt_ * (ay - damping_ * vy_);
    x_ += dt_ * vx_;
    y_ += dt_ * vy_;
    // Walls stop the mass.
    if (std::fabs(x_) > 1) x_ = std::copysign(1.0, x_), vx_ = 0;
    if (std::fabs(y_) > 1) y_ = std::copysign(1.0, y_), vy_ = 0;
    ++t_;
    double d = std::hypot(gx_ - x_, gy_ - y_);
    il::StepResult r;
    r.reward = -d - action_cost_ * (ax * ax + ay * ay);
    r.terminated = d < goal_radius_;
    if (r.terminated) r.reward += 10.0;
    r.truncated = !r.terminated && t_ >= max_steps_;
    info.set("distance", d);
    if (r.terminated || r.truncated) info.set("success", r.terminated ? 1.0 : 0.0);
    write(obs);
    return r;
  }

  std::vector<il::EpisodeMetric> episode_metrics() const override {
    return {{"success", "Success rate", il::MetricKind::Rate}, {"distance", "Final distance", il::MetricKind::Mean}};
  }

 private:
  void write(il::Observation& obs) const {
    auto s = obs.part<float>(0);
    s[0] = static_cast<float>(x_), s[1] = static_cast<float>(y_);
    s[2] = static_cast<float>(vx_), s[3] = static_cast<float>(vy_);
    s[4] = static_cast<float>(gx_ - x_), s[5] = static_cast<float>(gy_ - y_);
  }
  il::ObservationSpace obs_;
  il::ActionSpace act_;
  int64_t max_steps_;
  double dt_, damping_, goal_radius_, action_cost_;
  SplitMix64 rng_;
  double x_ = 0, y_ = 0, vx_ = 0, vy_ = 0, gx_ = 0, gy_ = 0;
  int64_t t_ = 0;
};

void describe(il::Schema& s) { il::declare_fields<PointMassArgs>(s); }

il::PluginObject* create(const il::Params& p, const il::CreateContext&) { return new PointMass(p); }

const char* kDetails =
    "Observation 'state' (float32, 6): [x, y, vx, vy, goal_x - x, goal_y - y].\n"
    "Action: force [fx, fy] in [-1, 1]^2. Reward: -distance - action_cost*|a|^2, +10 on reaching the goal.\n"
    "Info: distance (every step), success (0/1, at the episode's end).";

}  // namespace

IL_PLUGIN(il::PluginKind::Env, "2-D point mass reaching a random goal (example environment)", kDetails, describe,
          create, nullptr)
