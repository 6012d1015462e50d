// trap_env: an env whose spaces a test chooses, to check what the framework does when a policy
// does not fit them: a 6-value float 'state' (point_mass's size, so reach_controller accepts it)
// and an action of `action_dim` values whose Box has `low_values` lower bounds (1: broadcast; any
// other count than 1 or action_dim is malformed). With `fail_step` N > 0, step N of an episode
// throws (what a rollout must hand to its caller from whichever thread stepped the copy).
#include "il/env.h"

namespace {

class TrapEnv final : public il::Env {
 public:
  explicit TrapEnv(const il::Params& p)
      : fail_step_(p.has("fail_step") ? static_cast<int>(p.get_int("fail_step")) : 0) {
    obs_.parts.push_back({"state", il::Box{{6}, il::DType::Float32, {-1.0f}, {1.0f}}});
    act_.box = il::Box{{p.get_int("action_dim")},
                       il::DType::Float32,
                       std::vector<float>(static_cast<std::size_t>(p.get_int("low_values")), -1.0f),
                       {1.0f}};
  }
  const il::ObservationSpace& observation_space() const override { return obs_; }
  const il::ActionSpace& action_space() const override { return act_; }
  void reset(std::optional<uint64_t>, il::Observation obs, il::Info& info) override {
    info.clear();
    for (auto& v : obs.part<float>(0)) v = 0.5f;
    t_ = 0;
  }
  il::StepResult step(std::span<const float> a, il::Observation obs, il::Info&) override {
    il::check_action(act_, a, "trap_env");
    for (auto& v : obs.part<float>(0)) v = 0.5f;
    il::StepResult r;
    if (++t_ == fail_step_) throw il::Error("trap_env: step " + std::to_string(t_) + " fails");
    r.truncated = t_ >= 5;
    return r;
  }

 private:
  il::ObservationSpace obs_;
  il::ActionSpace act_;
  int fail_step_;
  int t_ = 0;
};

void describe(il::Schema& s) {
  s.add_int("action_dim", 1, "Action values").range(1, 16);
  s.add_int("low_values", 1, "Lower bounds given for the action Box").range(0, 16);
  s.add_int("fail_step", 0, "Step of an episode that throws (0: none)").range(0, 16);
}

il::PluginObject* create(const il::Params& p, const il::CreateContext&) { return new TrapEnv(p); }

}  // namespace

IL_PLUGIN(il::PluginKind::Env, "Test env with chosen action spaces", nullptr, describe, create, nullptr)
