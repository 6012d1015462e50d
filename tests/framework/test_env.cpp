// Env action checks (il::check_action), through the example env point_mass.
#include <gtest/gtest.h>

#include <cmath>
#include <span>

#include "il/env.h"
#include "il/registry.h"
#include "il_test/support.h"

using namespace il::test;

namespace {

// point_mass with its default parameters, reset with seed 1.
struct PointMass {
  std::shared_ptr<il::Env> env;
  il::ObservationBatch obs;
  il::Info info;
  PointMass() : env(make()), obs(env->observation_space(), 1) { env->reset(1, obs.at(0), info); }
  static std::shared_ptr<il::Env> make() {
    il::ComponentSpec spec;
    spec.plugin = "point_mass";
    spec.kind = il::PluginKind::Env;
    for (const auto& d : registry().get("point_mass").schema.params()) spec.params.set(d.name, d.default_value);
    return registry().create_as<il::Env>(spec);
  }
};

}  // namespace

TEST(Env, NonFiniteOrWrongSizeActionIsAnError) {
  PointMass pm;
  float bad[2] = {std::nanf(""), 0};
  EXPECT_THROW(pm.env->step(bad, pm.obs.at(0), pm.info), il::Error);
  float short_action[1] = {0};
  EXPECT_THROW(pm.env->step(std::span<const float>(short_action, 1), pm.obs.at(0), pm.info), il::Error);
}
