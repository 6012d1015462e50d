// Car physics against the Gymnasium recordings (docs/car_racing.md §7-§10, §13.1).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "sim/car_racing_sim.h"
#include "test_sim_common.h"

using namespace car_racing;
using nlohmann::json;

namespace {

struct Action {
  float steer, gas, brake;
};

Action scheduled(const json& traj, int k) {
  for (const auto& s : traj["action_schedule"])
    if (k >= s[0].get<int>() && k <= s[1].get<int>()) return {s[2].get<float>(), s[3].get<float>(), s[4].get<float>()};
  return {0, 0, 0};
}

double hull_dist(const CarRacingSim& sim, const json& rec) {
  const BodyState h = sim.hull();
  const double dx = h.x - rec["hull_position"][0].get<double>();
  const double dy = h.y - rec["hull_position"][1].get<double>();
  return std::sqrt(dx * dx + dy * dy);
}

// Python's hex(): no leading zeros.
std::string hex(uint128 v) {
  std::string digits;
  do {
    digits.insert(digits.begin(), "0123456789abcdef"[static_cast<unsigned>(v & 15)]);
    v >>= 4;
  } while (v != 0);
  return "0x" + digits;
}

}  // namespace

TEST(SimPhysics, AfterResetMatchesReference) {
  CarRacingSim sim;
  for (int seed = 0; seed < 5; ++seed) {
    SCOPED_TRACE(seed);
    const json ref = test::load_json(test::ref_dir(seed) + "/track.json");
    sim.reset(static_cast<uint64_t>(seed));
    const json& ar = ref["after_reset"];
    const BodyState h = sim.hull();
    EXPECT_FLOAT_EQ(h.x, ar["hull"]["position"][0].get<float>());
    EXPECT_FLOAT_EQ(h.y, ar["hull"]["position"][1].get<float>());
    EXPECT_NEAR(h.angle, ar["hull"]["angle"].get<double>(), 1e-6);
    EXPECT_NEAR(h.vx, ar["hull"]["linear_velocity"][0].get<double>(), 1e-6);
    EXPECT_NEAR(h.vy, ar["hull"]["linear_velocity"][1].get<double>(), 1e-6);
    for (int k = 0; k < 4; ++k) {
      const json& w = ar["wheels"][k];
      const BodyState b = sim.wheel_body(k);
      EXPECT_FLOAT_EQ(b.x, w["position"][0].get<float>());
      EXPECT_FLOAT_EQ(b.y, w["position"][1].get<float>());
      EXPECT_NEAR(b.angle, w["angle"].get<double>(), 1e-6);
      EXPECT_NEAR(sim.joint_angle(k), w["joint_angle"].get<double>(), 1e-6);
      EXPECT_EQ(sim.wheel_omega(k), w["omega"].get<double>());
    }
    EXPECT_EQ(sim.t(), 0.02);
    EXPECT_EQ(sim.track_attempts(), ref["track_generation_attempts"].get<int>());
    // Nothing but the track draws from the stream: the PCG64 state equals Gymnasium's.
    const auto& rs = ref["rng_after_reset"];
    EXPECT_EQ(hex(sim.rng()->state()), rs["state_hex"].get<std::string>());
    EXPECT_EQ(hex(sim.rng()->inc()), rs["inc_hex"].get<std::string>());
    EXPECT_EQ(sim.tile_visited_count(), 2);
    EXPECT_EQ(sim.reward(), 2000.0 / sim.num_tiles());
    // Tile sensors store the same float vertices as pybox2d.
    const json& tfv = ref["tile_fixture_vertices"];
    ASSERT_EQ(static_cast<int>(tfv.size()), sim.num_tiles());
    for (int i = 0; i < sim.num_tiles(); ++i) {
      const b2PolygonShape& shape = sim.tile_shape(i);
      ASSERT_EQ(shape.m_count, static_cast<int>(tfv[i].size())) << i;
      for (int v = 0; v < shape.m_count; ++v) {
        ASSERT_EQ(shape.m_vertices[v].x, tfv[i][v][0].get<float>()) << i;
        ASSERT_EQ(shape.m_vertices[v].y, tfv[i][v][1].get<float>()) << i;
      }
    }
    // Colours after reset (tiles touched by the reset step lost their shade).
    size_t k = 0;
    for (int i = 0; i < sim.num_tiles(); ++i) {
      const json& e = ref["road_poly"][k];
      for (int c = 0; c < 3; ++c) ASSERT_EQ(sim.tile_color(i)[c], e["color"][c].get<double>()) << i;
      k += sim.track().border[i] ? 2 : 1;
    }
  }
}

TEST(SimPhysics, TrajectoriesMatchReference) {
  CarRacingSim sim;
  for (int seed = 0; seed < 5; ++seed) {
    SCOPED_TRACE(seed);
    const json traj = test::load_json(test::ref_dir(seed) + "/trajectory.json");
    sim.reset(static_cast<uint64_t>(seed));
    const json& steps = traj["steps"];
    double max_early = 0, d49 = 0, d99 = 0, d299 = 0, max_all = 0, a99 = 0, a299 = 0;
    int first_diff = -1;
    for (int k = 0; k < static_cast<int>(steps.size()); ++k) {
      const Action a = scheduled(traj, k);
      const StepResult r = sim.step(a.steer, a.gas, a.brake);
      const json& rec = steps[k];
      ASSERT_EQ(sim.tile_visited_count(), rec["tile_visited_count"].get<int>()) << "step " << k;
      ASSERT_EQ(r.terminated, rec["terminated"].get<bool>()) << "step " << k;
      EXPECT_EQ(r.reward, rec["reward"].get<double>()) << "step " << k;
      EXPECT_EQ(sim.reward(), rec["reward_accumulated"].get<double>()) << "step " << k;
      const double d = hull_dist(sim, rec);
      max_all = std::max(max_all, d);
      if (k == 0) {
        const BodyState h = sim.hull();
        EXPECT_FLOAT_EQ(h.x, rec["hull_position"][0].get<float>());
        EXPECT_FLOAT_EQ(h.y, rec["hull_position"][1].get<float>());
        EXPECT_FLOAT_EQ(h.angle, rec["hull_angle"].get<float>());
        EXPECT_FLOAT_EQ(h.vx, rec["hull_linear_velocity"][0].get<float>());
        EXPECT_FLOAT_EQ(h.vy, rec["hull_linear_velocity"][1].get<float>());
        EXPECT_NEAR(h.angular_velocity, rec["hull_angular_velocity"].get<double>(), 1e-6);
        for (int w = 0; w < 4; ++w) {
          EXPECT_NEAR(sim.wheel_omega(w), rec["wheel_omega"][w].get<double>(), 1e-9);
          EXPECT_NEAR(sim.joint_angle(w), rec["wheel_joint_angle"][w].get<double>(), 1e-7);
        }
      }
      if (k < 10) {
        max_early = std::max(max_early, d);
        const BodyState h = sim.hull();
        EXPECT_NEAR(h.angle, rec["hull_angle"].get<double>(), 1e-5) << "step " << k;
        EXPECT_NEAR(h.vy, rec["hull_linear_velocity"][1].get<double>(), 1e-4) << "step " << k;
        for (int w = 0; w < 4; ++w)
          EXPECT_NEAR(sim.wheel_omega(w), rec["wheel_omega"][w].get<double>(), 1e-3) << "step " << k;
      }
      const BodyState h = sim.hull();
      const bool exact = h.x == rec["hull_position"][0].get<float>() && h.y == rec["hull_position"][1].get<float>() &&
                         h.angle == rec["hull_angle"].get<float>() &&
                         h.vx == rec["hull_linear_velocity"][0].get<float>() &&
                         h.vy == rec["hull_linear_velocity"][1].get<float>() &&
                         h.angular_velocity == rec["hull_angular_velocity"].get<float>();
      if (!exact && first_diff < 0) first_diff = k;
      const double da = std::abs(h.angle - rec["hull_angle"].get<double>());
      if (k == 49) d49 = d;
      if (k == 99) d99 = d, a99 = da;
      if (k == 299) d299 = d, a299 = da;
    }
    std::printf(
        "seed %d: first inexact hull step %d; hull drift max(0..9) %.3g, @49 %.3g, @99 %.3g (%.3g rad), "
        "@299 %.3g m (%.3g rad), max %.3g m\n",
        seed, first_diff, max_early, d49, d99, a99, d299, a299, max_all);
    EXPECT_LT(max_early, 1e-4);
    EXPECT_LT(d49, 1e-3);
    EXPECT_LT(d299, 3.0);
  }
}

TEST(SimPhysics, MassDataMatchesPybox2d) {
  CarRacingSim sim;
  sim.reset(0);
  const b2Body* h = sim.hull_b2();
  EXPECT_FLOAT_EQ(h->GetMass(), 7.0599999f);
  EXPECT_FLOAT_EQ(h->GetInertia(), 18.260365f);  // pybox2d `inertia`: about the body origin
  EXPECT_NEAR(h->GetLocalCenter().x, 1.477e-9, 1e-11);
  EXPECT_FLOAT_EQ(h->GetLocalCenter().y, -0.0825309f);
  for (int k = 0; k < 4; ++k) {
    EXPECT_FLOAT_EQ(sim.wheel_b2(k)->GetMass(), 0.06048f);
    EXPECT_FLOAT_EQ(sim.wheel_b2(k)->GetInertia(), 0.0074592f);
  }
}

TEST(SimPhysics, TileShapesAreNeverWelded) {
  // Box2D 2.4 welds vertices closer than 2.5 mm (2.3 does not); no tile comes close.
  CarRacingSim sim;
  for (uint64_t seed = 0; seed < 60; ++seed) {
    sim.reset(seed);
    for (int i = 0; i < sim.num_tiles(); ++i) ASSERT_EQ(sim.tile_shape(i).m_count, 4) << seed << " " << i;
  }
}

TEST(SimPhysics, RecordMatchesReadOuts) {
  CarRacingSim sim;
  sim.reset(1);
  sim.step(0.2f, 0.7f, 0.0f);
  const SimRecord r = sim.record();
  EXPECT_EQ(r.hull.x, sim.hull().x);
  EXPECT_EQ(r.wheel_omega[2], sim.wheel_omega(2));
  EXPECT_EQ(r.joint_angle[0], sim.joint_angle(0));
  EXPECT_EQ(r.wheels[3].y, sim.wheel_body(3).y);
  EXPECT_EQ(r.elapsed_steps, 1);
  EXPECT_EQ(r.t, sim.t());
}
