// reach_controller: a scripted PD controller for point_mass (the example expert).
#include <algorithm>

#include "il/policy.h"

namespace {

// The options, each declared once (il::declare_fields): name, default, doc and range together.
struct ReachArgs {
  double kp = 3.0;
  double kd = 1.5;
  template <class F>
  void fields(F& f) {
    f("kp", kp, "Proportional gain on the goal offset").range(0, 100);
    f("kd", kd, "Derivative gain on the velocity").range(0, 100);
  }
};

class ReachController final : public il::Policy {
 public:
  ReachController(const il::Params& p, const il::CreateContext& ctx)
      : ReachController(il::read_fields<ReachArgs>(p), ctx) {}
  ReachController(const ReachArgs& a, const il::CreateContext& ctx) : kp_(a.kp), kd_(a.kd) {
    if (ctx.observation_space) {
      const auto& part = ctx.observation_space->at("state");
      if (part.box.numel() != 6) throw il::Error("reach_controller needs point_mass's 6-value 'state' observation");
    }
  }
  std::string observation_part() const override { return "state"; }
  void act(const il::ObservationBatch& obs, std::span<float> actions, bool) override {
    const float* s = obs.part<float>("state");
    for (int64_t i = 0; i < obs.size(); ++i, s += 6) {
      actions[2 * i] = static_cast<float>(std::clamp(kp_ * s[4] - kd_ * s[2], -1.0, 1.0));
      actions[2 * i + 1] = static_cast<float>(std::clamp(kp_ * s[5] - kd_ * s[3], -1.0, 1.0));
    }
  }

 private:
  double kp_, kd_;
};

void describe(il::Schema& s) { il::declare_fields<ReachArgs>(s); }

il::PluginObject* create(const il::Params& p, const il::CreateContext& c) { return new ReachController(p, c); }

}  // namespace

IL_PLUGIN(il::PluginKind::Policy, "Scripted PD controller for point_mass (example expert)", nullptr, describe, create,
          nullptr)
