// car_racing_pilot: laps on CarRacingSim with the default (tuned) parameters, determinism, and the
// plugin's batch act against the shared control law.
#include <gtest/gtest.h>

#include <array>
#include <vector>

#include "il/error.h"
#include "il/policy.h"
#include "il/registry.h"
#include "il_test/support.h"
#include "pilot.h"
#include "sim/car_racing_sim.h"

namespace {

using car_racing_pilot::PilotParams;

struct Episode {
  double reward = 0;
  int steps = 0;
  bool lap = false;
  int tiles = 0, n_tiles = 0;
};

Episode drive(uint64_t seed, const PilotParams& p = {}) {
  car_racing::CarRacingSim sim;
  sim.reset(seed);
  std::array<float, car_racing::STATE_DIM> s{};
  Episode ep;
  while (true) {
    sim.state(s);
    float a[3];
    car_racing_pilot::pilot_act(s.data(), p, a);
    const auto r = sim.step(a[0], a[1], a[2]);
    ep.reward += r.reward;
    ep.steps += 1;
    if (r.terminated || r.truncated) {
      ep.lap = r.lap_finished;
      break;
    }
  }
  ep.tiles = sim.tile_visited_count();
  ep.n_tiles = sim.num_tiles();
  return ep;
}

TEST(CarRacingPilot, StateLayoutMatchesTheSim) {
  EXPECT_EQ(car_racing_pilot::STATE_DIM, car_racing::STATE_DIM);
  EXPECT_EQ(car_racing_pilot::AHEAD_POINTS, car_racing::STATE_AHEAD_POINTS);
  EXPECT_EQ(car_racing::state_names()[8], "lateral_offset");
  EXPECT_EQ(car_racing::state_names()[10], "ahead0_right");
}

TEST(CarRacingPilot, DrivesTrainingTracksToLapCompletion) {
  for (uint64_t seed : {0, 1, 2}) {
    const Episode ep = drive(seed);
    EXPECT_TRUE(ep.lap) << "seed " << seed;
    EXPECT_EQ(ep.tiles, ep.n_tiles) << "seed " << seed;
    EXPECT_GT(ep.reward, 900.0) << "seed " << seed;
    EXPECT_LT(ep.steps, 1000) << "seed " << seed;
  }
}

TEST(CarRacingPilot, SameSeedGivesTheSameEpisode) {
  const Episode a = drive(1), b = drive(1);
  EXPECT_EQ(a.reward, b.reward);
  EXPECT_EQ(a.steps, b.steps);
}

TEST(CarRacingPilot, ActionsStayInTheActionBox) {
  car_racing::CarRacingSim sim;
  sim.reset(3);
  std::array<float, car_racing::STATE_DIM> s{};
  for (int t = 0; t < 300; ++t) {
    sim.state(s);
    float a[3];
    car_racing_pilot::pilot_act(s.data(), PilotParams{}, a);
    ASSERT_GE(a[0], -1.0f);
    ASSERT_LE(a[0], 1.0f);
    ASSERT_GE(a[1], 0.0f);
    ASSERT_LE(a[1], 1.0f);
    ASSERT_GE(a[2], 0.0f);
    ASSERT_LT(a[2], 0.9f);  // never locks the wheels
    sim.step(a[0], a[1], a[2]);
  }
}

il::ObservationSpace state_space(int64_t n) {
  il::ObservationSpace space;
  il::ObservationPart part;
  part.name = "state";
  part.box.shape = {n};
  part.box.dtype = il::DType::Float32;
  part.box.low = {-1e30f};
  part.box.high = {1e30f};
  space.parts.push_back(part);
  return space;
}

il::ActionSpace action_space() {
  il::ActionSpace a;
  a.box.shape = {3};
  a.box.low = {-1.0f, 0.0f, 0.0f};
  a.box.high = {1.0f, 1.0f, 1.0f};
  return a;
}

il::ComponentSpec pilot_spec(il::PluginRegistry& reg) {
  il::ComponentSpec spec;
  spec.plugin = "car_racing_pilot";
  spec.kind = il::PluginKind::Policy;
  for (const auto& d : reg.get("car_racing_pilot").schema.params()) spec.params.set(d.name, d.default_value);
  return spec;
}

// the schema defaults are the tuned PilotParams
TEST(CarRacingPilot, PluginIsAPolicyWhoseDefaultsAreTheTunedParameters) {
  il::PluginRegistry reg({il::test::plugin_dir()});
  const auto& plugin = reg.get("car_racing_pilot");
  EXPECT_EQ(plugin.kind(), il::PluginKind::Policy);
  const PilotParams defaults;
  for (const auto& info : car_racing_pilot::PILOT_PARAMS) {
    const auto* d = plugin.schema.find(info.name);
    ASSERT_NE(d, nullptr) << info.name;
    EXPECT_EQ(std::get<double>(d->default_value), defaults.*(info.member)) << info.name;
  }
}

TEST(CarRacingPilot, PluginActsOnEveryBatchRowLikeTheControlLaw) {
  il::PluginRegistry reg({il::test::plugin_dir()});
  const il::ObservationSpace space = state_space(car_racing::STATE_DIM);
  const il::ActionSpace actions_space = action_space();
  auto policy = reg.create_as<il::Policy>(pilot_spec(reg), {&space, &actions_space});
  EXPECT_EQ(policy->observation_part(), "state");

  // a batch of 3 different states: seeds 0, 1, 2 after 100 pilot steps
  constexpr int64_t N = 3;
  il::ObservationBatch obs(space, N);
  float* rows = obs.part<float>("state");
  for (int64_t i = 0; i < N; ++i) {
    car_racing::CarRacingSim sim;
    sim.reset(static_cast<uint64_t>(i));
    std::array<float, car_racing::STATE_DIM> s{};
    for (int t = 0; t < 100 + 37 * i; ++t) {
      sim.state(s);
      float a[3];
      car_racing_pilot::pilot_act(s.data(), PilotParams{}, a);
      sim.step(a[0], a[1], a[2]);
    }
    sim.state(std::span<float, car_racing::STATE_DIM>(rows + i * car_racing::STATE_DIM, car_racing::STATE_DIM));
  }
  std::vector<float> actions(3 * N, -7.0f);
  policy->act(obs, actions, true);
  for (int64_t i = 0; i < N; ++i) {
    float expect[3];
    car_racing_pilot::pilot_act(rows + i * car_racing::STATE_DIM, PilotParams{}, expect);
    for (int k = 0; k < 3; ++k) EXPECT_EQ(actions[3 * i + k], expect[k]) << "row " << i << " action " << k;
  }
}

TEST(CarRacingPilot, PluginRejectsAnotherObservation) {
  il::PluginRegistry reg({il::test::plugin_dir()});
  const il::ObservationSpace space = state_space(6);
  EXPECT_THROW(reg.create_as<il::Policy>(pilot_spec(reg), {&space, nullptr}), il::Error);
}

}  // namespace
