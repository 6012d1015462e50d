// car_racing_pilot: the scripted privileged controller for car_racing as a policy plugin. It reads
// the 35-float `state` observation (CarRacingSim::state()) and applies the control law of
// pilot.h to every row of the batch. Stateless and deterministic.
#include <string>

#include "il/policy.h"
#include "pilot.h"

namespace {

using car_racing_pilot::PILOT_PARAMS;
using car_racing_pilot::PilotParams;
using car_racing_pilot::STATE_DIM;

class CarRacingPilot final : public il::Policy {
 public:
  CarRacingPilot(const il::Params& params, const il::CreateContext& ctx) {
    for (const auto& info : PILOT_PARAMS) p_.*(info.member) = params.get_float(info.name);
    if (ctx.observation_space) {
      const auto& part = ctx.observation_space->at("state");
      if (part.box.numel() != STATE_DIM || part.box.dtype != il::DType::Float32)
        throw il::Error("car_racing_pilot needs car_racing's 35-value float32 'state' observation, got " +
                        part.box.str());
    }
    if (ctx.action_space && (ctx.action_space->discrete || ctx.action_space->dim() != 3))
      throw il::Error("car_racing_pilot needs car_racing's continuous 3-value action space, got " +
                      ctx.action_space->str());
  }
  std::string observation_part() const override { return "state"; }
  void act(const il::ObservationBatch& obs, std::span<float> actions, bool) override {
    const float* s = obs.part<float>("state");
    if (actions.size() < static_cast<size_t>(3 * obs.size()))
      throw il::Error("car_racing_pilot: action buffer too small for the batch");
    for (int64_t i = 0; i < obs.size(); ++i) car_racing_pilot::pilot_act(s + STATE_DIM * i, p_, &actions[3 * i]);
  }

 private:
  PilotParams p_;
};

void describe(il::Schema& s) {
  const PilotParams defaults;
  for (const auto& info : PILOT_PARAMS)
    s.add_float(info.name, defaults.*(info.member), info.doc).range(info.lo, info.hi);
}

il::PluginObject* create(const il::Params& p, const il::CreateContext& c) { return new CarRacingPilot(p, c); }

const char* const DETAILS =
    "Pure pursuit with a speed-dependent look-ahead on the centre-line points of the privileged 'state' "
    "observation, a speed profile v = min_i sqrt(a_lat/kappa_i + 2 a_brake (s_i - margin)) from the curvature "
    "of the points ahead, and gas/brake on the speed error (traction control, brake below the 0.9 lock). "
    "Deterministic and stateless. Control law: plugins/car_racing_pilot/pilot.h.";

}  // namespace

IL_PLUGIN(il::PluginKind::Policy, "Scripted privileged CarRacing controller (pure pursuit + curvature speed profile)",
          DETAILS, describe, create, nullptr)
