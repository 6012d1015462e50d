// Car physics against the Gymnasium recordings (docs/car_racing.md §7-§10, §13.1).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>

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

// The default physics (Box2D 2.4.1's arithmetic) against the recordings: exact rewards, tiles and
// termination, a pose that drifts by 2.4's revolute joint (docs/car_racing.md §13.1).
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

// physics = pybox2d (the car solver in Box2D 2.3.0's arithmetic, docs/car_racing.md §10.7): every
// recorded quantity of every step of the five recordings, to the bit.
TEST(SimPhysics, Pybox2dPhysicsMatchesTheRecordingsToTheBit) {
  SimOptions opts;
  opts.physics = Box2DVersion::V2_3;
  CarRacingSim sim(opts);
  for (int seed = 0; seed < 5; ++seed) {
    SCOPED_TRACE(seed);
    const json traj = test::load_json(test::ref_dir(seed) + "/trajectory.json");
    sim.reset(static_cast<uint64_t>(seed));
    const json& steps = traj["steps"];
    ASSERT_EQ(steps.size(), 300u);
    for (int k = 0; k < static_cast<int>(steps.size()); ++k) {
      SCOPED_TRACE("step " + std::to_string(k));
      const Action a = scheduled(traj, k);
      const StepResult r = sim.step(a.steer, a.gas, a.brake);
      const json& rec = steps[k];
      const BodyState h = sim.hull();
      ASSERT_EQ(h.x, rec["hull_position"][0].get<float>());
      ASSERT_EQ(h.y, rec["hull_position"][1].get<float>());
      ASSERT_EQ(h.angle, rec["hull_angle"].get<float>());
      ASSERT_EQ(h.vx, rec["hull_linear_velocity"][0].get<float>());
      ASSERT_EQ(h.vy, rec["hull_linear_velocity"][1].get<float>());
      ASSERT_EQ(h.angular_velocity, rec["hull_angular_velocity"].get<float>());
      for (int w = 0; w < 4; ++w) {
        ASSERT_EQ(sim.wheel_omega(w), rec["wheel_omega"][w].get<double>()) << "wheel " << w;
        ASSERT_EQ(sim.joint_angle(w), rec["wheel_joint_angle"][w].get<float>()) << "wheel " << w;
      }
      ASSERT_EQ(sim.tile_visited_count(), rec["tile_visited_count"].get<int>());
      ASSERT_EQ(r.reward, rec["reward"].get<double>());
      ASSERT_EQ(sim.reward(), rec["reward_accumulated"].get<double>());
      ASSERT_EQ(r.terminated, rec["terminated"].get<bool>());
    }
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

// The car solver (sim/car_solver.h) and the tile sensors (sim/tile_sensors.h) against
// b2World::Step and Box2D's own sensor contacts, in lockstep, to the bit: poses, velocities, joint
// angles, wheel model, every tile's colour and visit, rewards and termination after every step. The
// workloads cover what the solver must get right: random actions over the whole box (hard
// braking, full steering lock resting on the joint limits, grass), driving off the playfield,
// a car left standing long enough for its island to fall asleep and be woken again, several
// episodes in one world, and a multi-word seed.
TEST(SimPhysics, CarSolverMatchesBox2dStepByStep) {
  SimOptions oracle_opts;
  oracle_opts.box2d_solver = true;
  CarRacingSim fast, oracle(oracle_opts);
  auto same_body = [](const BodyState& a, const BodyState& b) { return std::memcmp(&a, &b, sizeof(BodyState)) == 0; };
  uint64_t rng = 0x9E3779B97F4A7C15ULL;
  auto uniform = [&](float lo, float hi) {
    rng ^= rng << 13, rng ^= rng >> 7, rng ^= rng << 17;
    return lo + (hi - lo) * static_cast<float>(rng >> 40) / static_cast<float>(1ULL << 24);
  };
  int steps = 0, fixed_points = 0, slept = 0;
  for (int episode = 0; episode < 24; ++episode) {
    SCOPED_TRACE("episode " + std::to_string(episode));
    const uint64_t seed = 1000 + static_cast<uint64_t>(episode);
    fast.reset(seed);
    oracle.reset(seed);
    for (int t = 0; t < 700; ++t) {
      SCOPED_TRACE("step " + std::to_string(t));
      Action a{uniform(-1, 1), uniform(0, 1), uniform(0, 1)};
      if (episode % 4 == 1 && t < 80) a = {0, 0, 0};           // standing still: the island falls asleep
      if (episode % 4 == 2) a = {uniform(-1, 1), 1.0f, 0.0f};  // full gas, random steering
      if (episode % 4 == 3) a = {t % 100 < 50 ? 1.0f : -1.0f, 0.6f, t % 37 == 0 ? 1.0f : 0.0f};
      const StepResult rf = fast.step(a.steer, a.gas, a.brake);
      const StepResult ro = oracle.step(a.steer, a.gas, a.brake);
      ++steps;
      fixed_points += fast.last_velocity_iterations() < 180;
      slept += !oracle.hull_b2()->IsAwake();
      const SimRecord f = fast.record(), o = oracle.record();
      ASSERT_TRUE(same_body(f.hull, o.hull)) << f.hull.x << " " << o.hull.x;
      for (int k = 0; k < 4; ++k) {
        ASSERT_TRUE(same_body(f.wheels[k], o.wheels[k])) << "wheel " << k;
        ASSERT_EQ(std::memcmp(&f.joint_angle[k], &o.joint_angle[k], sizeof(float)), 0) << "joint " << k;
        ASSERT_EQ(f.wheel_omega[k], o.wheel_omega[k]);
        ASSERT_EQ(fast.wheel_on_grass(k), oracle.wheel_on_grass(k));
      }
      ASSERT_EQ(f.tile_visited_count, o.tile_visited_count);
      ASSERT_EQ(f.reward_accumulated, o.reward_accumulated);
      ASSERT_EQ(rf.reward, ro.reward);
      ASSERT_EQ(rf.terminated, ro.terminated);
      ASSERT_EQ(rf.truncated, ro.truncated);
      ASSERT_EQ(fast.num_particles(), oracle.num_particles());
      ASSERT_EQ(fast.new_lap(), oracle.new_lap());
      for (int i = 0; i < fast.num_tiles(); ++i) {
        ASSERT_EQ(fast.tile_color(i), oracle.tile_color(i)) << "tile " << i;  // hull contacts recolour
        ASSERT_EQ(fast.tile_visited(i), oracle.tile_visited(i)) << "tile " << i;
      }
      if (rf.terminated || rf.truncated) break;
    }
  }
  // One more episode with a seed of several words.
  const std::array<uint32_t, 3> words{7, 0xdeadbeef, 42};
  fast.reset_words(words);
  oracle.reset_words(words);
  for (int t = 0; t < 50; ++t) {
    fast.step(0.3f, 0.8f, 0.0f);
    oracle.step(0.3f, 0.8f, 0.0f);
    ASSERT_TRUE(same_body(fast.hull(), oracle.hull()));
  }
  // Moved far beyond the tiles (outside the sensors' grid) and back: the wheels leave every tile,
  // and touch again what Box2D's contacts touch.
  for (const double dx : {800.0, -800.0}) {
    fast.debug_translate_car(dx, 0);
    oracle.debug_translate_car(dx, 0);
    for (int t = 0; t < 5; ++t) {
      const StepResult rf = fast.step(0.0f, 0.5f, 0.0f), ro = oracle.step(0.0f, 0.5f, 0.0f);
      ASSERT_TRUE(same_body(fast.hull(), oracle.hull()));
      ASSERT_EQ(rf.reward, ro.reward);
      for (int k = 0; k < 4; ++k) ASSERT_EQ(fast.wheel_on_grass(k), oracle.wheel_on_grass(k)) << "wheel " << k;
    }
    if (dx > 0) {
      for (int k = 0; k < 4; ++k) EXPECT_TRUE(fast.wheel_on_grass(k)) << "wheel " << k << " touches a tile";
    }
  }
  // The workloads must reach what they are meant to test.
  EXPECT_GT(slept, 0) << "no episode let the car fall asleep";
  EXPECT_GT(fixed_points, steps / 2) << "the velocity iterations rarely reached a fixed point";
  std::printf("%d steps, %d solved before the 180th velocity iteration, %d asleep\n", steps, fixed_points, slept);
}
