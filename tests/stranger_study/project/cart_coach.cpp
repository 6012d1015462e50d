// cart_coach: the scripted expert of cart_reach, a PD controller on the gap to the dock. It
// checks the spaces it is made for, so a mismatch is a spec error, not a wrong-sized write.
#include <algorithm>

#include "il/policy.h"

namespace {

class CartCoach final : public il::Policy {
 public:
  CartCoach(const il::Params& p, const il::CreateContext& ctx) : kp_(p.get_float("kp")), kd_(p.get_float("kd")) {
    if (!ctx.observation_space || !ctx.action_space) throw il::Error("cart_coach needs the env's spaces");
    if (ctx.observation_space->at("kinematics").box.numel() != 3 || ctx.action_space->dim() != 1)
      throw il::Error("cart_coach needs cart_reach's 3-value 'kinematics' and a 1-D action, got " +
                      ctx.observation_space->str() + " and " + ctx.action_space->str());
  }
  std::string observation_part() const override { return "kinematics"; }
  void act(const il::ObservationBatch& obs, std::span<float> actions, bool) override {
    const float* s = obs.part<float>("kinematics");
    for (int64_t i = 0; i < obs.size(); ++i, s += 3)
      actions[static_cast<std::size_t>(i)] =
          static_cast<float>(std::clamp(kp_ * (s[2] - s[0]) - kd_ * s[1], -1.0, 1.0));
  }

 private:
  double kp_, kd_;
};

void describe(il::Schema& s) {
  s.add_float("kp", 2.0, "Gain on the gap to the dock").range(0, 100);
  s.add_float("kd", 1.0, "Gain on the velocity").range(0, 100);
}

il::PluginObject* create(const il::Params& p, const il::CreateContext& c) { return new CartCoach(p, c); }

}  // namespace

IL_PLUGIN(il::PluginKind::Policy, "PD expert for cart_reach (a stranger's scripted expert)", nullptr, describe, create,
          nullptr)
