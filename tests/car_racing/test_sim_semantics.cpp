// Gymnasium semantics the port must keep (docs/car_racing.md §4, §8, §9, §14).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "sim/car_racing_sim.h"
#include "test_sim_common.h"

using namespace car_racing;

namespace {

Track track_from(NumpyRng& rng) {
  Track t;
  std::vector<TrackPoint> scratch;
  generate_track(rng, t, scratch);
  return t;
}

bool same_points(const Track& a, const Track& b) {
  if (a.points.size() != b.points.size()) return false;
  for (size_t i = 0; i < a.points.size(); ++i)
    if (a.points[i].alpha != b.points[i].alpha || a.points[i].beta != b.points[i].beta ||
        a.points[i].x != b.points[i].x || a.points[i].y != b.points[i].y)
      return false;
  return true;
}

struct Snapshot {
  BodyState hull;
  std::array<double, 4> omega;
  double reward;
  int visited;
  bool operator==(const Snapshot& o) const {
    return hull.x == o.hull.x && hull.y == o.hull.y && hull.angle == o.hull.angle && hull.vx == o.hull.vx &&
           hull.vy == o.hull.vy && hull.angular_velocity == o.hull.angular_velocity && omega == o.omega &&
           reward == o.reward && visited == o.visited;
  }
};

Snapshot snap(const CarRacingSim& s) {
  return {s.hull(),
          {s.wheel_omega(0), s.wheel_omega(1), s.wheel_omega(2), s.wheel_omega(3)},
          s.reward(),
          s.tile_visited_count()};
}

std::vector<Snapshot> drive(CarRacingSim& sim, uint64_t seed, int steps) {
  sim.reset(seed);
  std::vector<Snapshot> out{snap(sim)};
  for (int k = 0; k < steps; ++k) {
    const float steer = k < 60 ? 0.0f : (k < 120 ? -0.5f : 0.5f);
    sim.step(steer, k % 200 < 150 ? 0.8f : 0.0f, k % 200 >= 170 ? 0.5f : 0.0f);
    out.push_back(snap(sim));
  }
  return out;
}

// Seed 0's domain randomisation colours: the road's, then the background's.
const std::array<double, 3> kDrRoadSeed0{133.76195433750541, 56.65520989041276, 8.604440026600885};
const std::array<double, 3> kDrBgSeed0{3.47080346099111, 170.78675023205722, 191.67867122832155};

// Seed 0, 60 steps of full gas, then 40 of full brake.
void lock_the_wheels(CarRacingSim& sim) {
  sim.reset(0);
  for (int k = 0; k < 60; ++k) sim.step(0, 1, 0);
  for (int k = 0; k < 40; ++k) sim.step(0, 0, 1);
}

}  // namespace

TEST(SimSemantics, ResetPerformsOnePhysicsStep) {
  CarRacingSim sim;
  sim.reset(0);
  EXPECT_EQ(sim.t(), 0.02);
  EXPECT_EQ(sim.elapsed_steps(), 0);
  // The un-rotated wheel offsets are pulled together by the reset step (docs/car_racing.md §7).
  EXPECT_NEAR(sim.hull().angle, -0.08471342921257019, 1e-7);
  EXPECT_NE(static_cast<double>(sim.hull().angle), sim.track().points[0].beta);
  EXPECT_TRUE(sim.tile_visited(0));
  EXPECT_TRUE(sim.tile_visited(1));
  EXPECT_EQ(sim.tile_visited_count(), 2);
  EXPECT_EQ(sim.reward(), 6.269592476489028);
  Scene scene;
  sim.fill_scene(scene);
  EXPECT_EQ(scene.t, 0.02);
  EXPECT_EQ(scene.hud.score, 6.269592476489028);
}

TEST(SimSemantics, FirstStepRewardIncludesResetTiles) {
  CarRacingSim sim;
  sim.reset(0);
  const StepResult r = sim.step(0, 0, 0);
  EXPECT_EQ(r.reward, 6.169592476489028);
  EXPECT_FALSE(r.terminated);
  EXPECT_FALSE(r.truncated);
  EXPECT_EQ(sim.elapsed_steps(), 1);
  Scene scene;
  sim.fill_scene(scene);
  EXPECT_EQ(scene.hud.score, 6.269592476489028);  // rendered before this step's -0.1
  EXPECT_EQ(sim.t(), 0.02 + 1.0 / 50);
}

TEST(SimSemantics, TimeAccumulatesLikePython) {
  CarRacingSim sim;
  sim.reset(1);
  for (int k = 0; k < 48; ++k) sim.step(0, 0, 0);
  EXPECT_LT(sim.t(), 1.0);
  sim.step(0, 0, 0);  // 0-based step 48
  EXPECT_EQ(sim.t(), 1.0000000000000004);
}

TEST(SimSemantics, LeavingPlayfieldGivesMinus100AndTerminates) {
  CarRacingSim sim;
  sim.reset(0);
  sim.step(0, 0, 0);
  const double before = sim.reward();
  sim.debug_translate_car(PLAYFIELD + 20 - sim.hull().x, 0);
  const StepResult r = sim.step(0, 0, 0);
  EXPECT_EQ(r.reward, -100);
  EXPECT_TRUE(r.terminated);
  EXPECT_FALSE(r.lap_finished);
  EXPECT_NEAR(sim.reward(), before - 0.1, 1e-12);  // env.reward keeps only the -0.1
  // Negative side and y too.
  sim.reset(0);
  sim.debug_translate_car(0, -PLAYFIELD - 5 - sim.hull().y);
  EXPECT_TRUE(sim.step(0, 0, 0).terminated);
}

TEST(SimSemantics, AllTilesVisitedTerminatesWithLapFinished) {
  CarRacingSim sim;
  sim.reset(2);
  const int n = sim.num_tiles();
  for (int i = 0; i < n - 1; ++i) sim.debug_visit_tile(i);
  StepResult r = sim.step(0, 0, 0);
  EXPECT_FALSE(r.terminated);
  sim.debug_visit_tile(n - 1);
  EXPECT_EQ(sim.tile_visited_count(), n);
  r = sim.step(0, 0, 0);
  EXPECT_TRUE(r.terminated);
  EXPECT_TRUE(r.lap_finished);
  EXPECT_NEAR(r.reward, 1000.0 / n - 0.1, 1e-9);
  EXPECT_NEAR(sim.reward(), 1000.0 - 0.2, 1e-9);
}

TEST(SimSemantics, NewLapNeedsTileZeroAfterLapCompletePercent) {
  SimOptions opts;
  opts.lap_complete_percent = 0.5;
  CarRacingSim sim(opts);
  sim.reset(3);
  const int n = sim.num_tiles();
  sim.debug_unvisit_tile(0);  // normally tile 0 is visited at reset, so new_lap never triggers
  for (int i = 1; i <= n / 2 + 1; ++i) sim.debug_visit_tile(i);
  EXPECT_FALSE(sim.new_lap());
  sim.debug_visit_tile(0);
  EXPECT_TRUE(sim.new_lap());
  const StepResult r = sim.step(0, 0, 0);
  EXPECT_TRUE(r.terminated);
  EXPECT_TRUE(r.lap_finished);
}

TEST(SimSemantics, TruncatesAtStep1000AndResetRestartsTheCount) {
  CarRacingSim sim;
  sim.reset(4);
  for (int k = 1; k < 1000; ++k) ASSERT_FALSE(sim.step_discrete(0).truncated) << k;
  const StepResult r = sim.step_discrete(0);
  EXPECT_TRUE(r.truncated);
  EXPECT_FALSE(r.terminated);
  EXPECT_EQ(sim.elapsed_steps(), 1000);
  sim.reset(4);
  EXPECT_EQ(sim.elapsed_steps(), 0);
}

TEST(SimSemantics, WithoutTheTimeLimitStep1000DoesNotTruncate) {
  SimOptions opts;
  opts.time_limit = false;
  CarRacingSim untimed(opts);
  untimed.reset(4);
  for (int k = 0; k < 1000; ++k) ASSERT_FALSE(untimed.step_discrete(0).truncated);
}

TEST(SimSemantics, DiscreteActionsSetTheirSteerGasAndBrake) {
  CarRacingSim sim;
  sim.reset(0);
  struct Want {
    double steer, gas, brake;
  };
  const Want want[5] = {{0, 0, 0}, {-0.6, 0, 0}, {0.6, 0, 0}, {0, 0.2, 0}, {0, 0, 0.8}};
  for (int a = 0; a < 5; ++a) {
    sim.reset(0);
    sim.step_discrete(a);
    sim.step_discrete(a);  // gas ramps by 0.1 per step
    EXPECT_EQ(sim.wheel_steer(0), want[a].steer) << a;
    EXPECT_EQ(sim.wheel_steer(1), want[a].steer) << a;
    EXPECT_EQ(sim.wheel_steer(2), 0.0) << a;
    EXPECT_EQ(sim.wheel_gas(2), want[a].gas) << a;
    EXPECT_EQ(sim.wheel_gas(3), want[a].gas) << a;
    EXPECT_EQ(sim.wheel_gas(0), 0.0) << a;
    for (int w = 0; w < 4; ++w) EXPECT_EQ(sim.wheel_brake(w), want[a].brake) << a;
  }
}

// Continuous: steer is negated, gas clipped and ramped by 0.1 per step, brake not clipped.
TEST(SimSemantics, ContinuousActionNegatesSteerClipsAndRampsGasAndKeepsBrake) {
  CarRacingSim sim;
  sim.reset(0);
  sim.step(0.3f, 1.0f, 0.0f);
  EXPECT_EQ(sim.wheel_steer(0), -0.30000001192092896);
  EXPECT_EQ(sim.wheel_gas(2), 0.1);
  sim.step(0.0f, 5.0f, 2.0f);
  EXPECT_EQ(sim.wheel_gas(2), 0.2);
  EXPECT_EQ(sim.wheel_brake(0), 2.0);
  sim.step(0.0f, -1.0f, 0.0f);
  EXPECT_EQ(sim.wheel_gas(2), 0.0);
}

TEST(SimSemantics, StepOrFillSceneBeforeResetThrows) {
  CarRacingSim sim;
  EXPECT_THROW(sim.step(0, 0, 0), std::logic_error);  // before reset
  Scene scene;
  EXPECT_THROW(sim.fill_scene(scene), std::logic_error);
}

TEST(SimSemantics, NonFiniteContinuousActionsThrowWithoutStepping) {
  CarRacingSim sim;
  sim.reset(0);
  EXPECT_THROW(sim.step(NAN, 0, 0), std::invalid_argument);
  EXPECT_THROW(sim.step(0, INFINITY, 0), std::invalid_argument);
  EXPECT_THROW(sim.step(0, 0, -INFINITY), std::invalid_argument);
  EXPECT_EQ(sim.elapsed_steps(), 0);  // rejected actions do not step
}

TEST(SimSemantics, OutOfRangeDiscreteActionsThrowNamingTheValidOnesWithoutStepping) {
  CarRacingSim sim;
  sim.reset(0);
  EXPECT_THROW(sim.step_discrete(-1), std::invalid_argument);
  EXPECT_THROW(sim.step_discrete(5), std::invalid_argument);
  try {
    sim.step_discrete(7);
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("{0,1,2,3,4}"), std::string::npos);
  }
  EXPECT_EQ(sim.elapsed_steps(), 0);  // rejected actions do not step
}

TEST(SimSemantics, TouchedTilesLoseTheirShade) {
  CarRacingSim sim;
  sim.reset(0);
  // Tile 1 (shade 104.55) was touched during reset; tile 2 (107.1) not yet.
  EXPECT_EQ(sim.tile_color(1)[0], 102.0);
  EXPECT_EQ(sim.tile_color(2)[0], 102 + 0.01 * 2 * 255);
  EXPECT_EQ(sim.tile_color(5)[0], 102 + 0.01 * 2 * 255);
  for (int k = 0; k < 60 && !sim.tile_visited(5); ++k) sim.step(0, 1, 0);
  ASSERT_TRUE(sim.tile_visited(5));
  EXPECT_EQ(sim.tile_color(5)[0], 102.0);
  EXPECT_EQ(sim.tile_color(8)[0], 102 + 0.01 * 2 * 255);
}

TEST(SimSemantics, SceneRoadSharesTheTileColours) {
  CarRacingSim sim;
  sim.reset(0);
  Scene scene;
  sim.fill_scene(scene);
  ASSERT_EQ(scene.road, &sim.road());
  EXPECT_EQ((*scene.road)[0].color, &sim.tile_color(0));  // the render list shares the colour
}

TEST(SimSemantics, DomainRandomizationDrawsPrecedeTrack) {
  SimOptions opts;
  opts.domain_randomize = true;
  CarRacingSim sim(opts);
  sim.reset(0);
  const std::array<double, 3>& road = kDrRoadSeed0;
  const std::array<double, 3>& bg = kDrBgSeed0;
  EXPECT_EQ(sim.road_color(), road);
  EXPECT_EQ(sim.bg_color(), bg);
  EXPECT_EQ(sim.grass_color(), (std::array<double, 3>{bg[0], bg[1] + 20, bg[2]}));  // idx 1
  NumpyRng rng(0);
  for (int k = 0; k < 6; ++k) rng.uniform(0, 210);
  rng.integers(3);
  EXPECT_TRUE(same_points(sim.track(), track_from(rng)));
  EXPECT_EQ(sim.tile_color(2), (std::array<double, 3>{road[0] + 5.1, road[1] + 5.1, road[2] + 5.1}));
  EXPECT_EQ(sim.tile_color(1), road);  // touched during reset: plain road colour
}

// options={"randomize": False}: no draws, colours kept, same track as without DR.
TEST(SimSemantics, ResetWithoutRandomizeKeepsTheColoursAndDrawsNone) {
  SimOptions opts;
  opts.domain_randomize = true;
  CarRacingSim sim(opts);
  sim.reset(0);
  sim.reset(0, false);
  EXPECT_EQ(sim.road_color(), kDrRoadSeed0);
  NumpyRng plain(0);
  EXPECT_TRUE(same_points(sim.track(), track_from(plain)));
}

TEST(SimSemantics, UnseededResetContinuesTheStream) {
  CarRacingSim sim;
  sim.reset(0);
  sim.reset();
  NumpyRng rng(0);
  track_from(rng);
  const Track second = track_from(rng);
  EXPECT_TRUE(same_points(sim.track(), second));
  EXPECT_TRUE(sim.rng()->state() == rng.state());
}

// Big seeds as words.
TEST(SimSemantics, ResetWithSeedWordsGivesTheBigSeedsTrack) {
  CarRacingSim sim;
  sim.reset(0);
  sim.reset();  // after other resets: the words alone decide the track
  const uint32_t words[2] = {7, 256};
  sim.reset_words(words);
  EXPECT_EQ(sim.track().points[0].x, 133.00745404034342);
}

TEST(SimSemantics, SameSeedAndActionsGiveTheSameDrive) {
  CarRacingSim a, b;
  const auto ta = drive(a, 1, 400);
  const auto tb = drive(b, 1, 400);
  EXPECT_TRUE(ta == tb);
}

TEST(SimSemantics, ReusedSimDrivesLikeAFreshOne) {
  CarRacingSim a, reused;
  const auto ta = drive(a, 1, 400);
  drive(reused, 3, 250);
  drive(reused, 0, 50);
  const auto tr = drive(reused, 1, 400);
  EXPECT_TRUE(ta == tr);
}

TEST(SimSemantics, SceneHasTheCarFixturesInCreationOrderAndTheHullPose) {
  CarRacingSim sim;
  sim.reset(0);
  Scene scene;
  sim.fill_scene(scene);
  EXPECT_EQ(scene.car.hull_fixtures[0].count, 4);
  EXPECT_EQ(scene.car.hull_fixtures[2].count, 8);
  // POLY1 is the front spoiler (y = 2.2..2.6 m), POLY4 the rear wing (y = -2.4..-1.8 m).
  for (int v = 0; v < 4; ++v) {
    EXPECT_GT(scene.car.hull_fixtures[0].v[v][1], 2.1f);
    EXPECT_LT(scene.car.hull_fixtures[3].v[v][1], -1.7f);
    EXPECT_EQ(scene.car.wheel_fixture[0].count, 4);
  }
  EXPECT_EQ(scene.car.hull_angle, sim.hull().angle);
  EXPECT_EQ(scene.car.hull.px, sim.hull().x);
  EXPECT_FLOAT_EQ(scene.car.hull.s, std::sin(sim.hull().angle));
}

TEST(SimSemantics, StateNamesNameEveryComponent) {
  ASSERT_EQ(state_names().size(), static_cast<size_t>(STATE_DIM));
  EXPECT_EQ(state_names()[8], "lateral_offset");
  EXPECT_EQ(state_names()[STATE_DIM - 1], "on_grass_rr");
}

TEST(SimSemantics, StateAfterResetIsOnTheCentreLineWithTheTrackAhead) {
  CarRacingSim sim;
  sim.reset(0);
  std::array<float, STATE_DIM> s{};
  sim.state(s);
  EXPECT_NEAR(s[8], 0.0f, 0.1f);   // starts on the centre line
  EXPECT_NEAR(s[9], 0.0f, 0.01f);  // and along it
  for (int k = 0; k < STATE_AHEAD_POINTS; ++k) {
    EXPECT_GT(s[11 + 2 * k], 0.8f * 3.5f * 2 * (k + 1) - 3.0f) << k;  // ahead of the car
    EXPECT_LT(std::abs(s[10 + 2 * k]), 3.5f * 2 * (k + 1)) << k;
  }
  EXPECT_FLOAT_EQ(s[30], 2.0f / sim.num_tiles());
  for (int k = 0; k < 4; ++k) EXPECT_EQ(s[31 + k], 0.0f);
}

TEST(SimSemantics, StateWhileDrivingShowsTheForwardSpeedAndTheNearestTile) {
  CarRacingSim sim;
  sim.reset(0);
  std::array<float, STATE_DIM> s{};
  for (int k = 0; k < 50; ++k) sim.step(0, 1, 0);
  sim.state(s);
  EXPECT_GT(s[0], 10.0f);  // driving forward
  EXPECT_LT(std::abs(s[1]), 1.0f);
  EXPECT_GT(sim.nearest_tile(), 4);
}

// Off the road to the right: positive lateral offset, wheels on grass.
TEST(SimSemantics, StateOffTheRoadShowsTheLateralOffsetAndTheWheelsOnGrass) {
  CarRacingSim sim;
  sim.reset(0);
  std::array<float, STATE_DIM> s{};
  const TrackPoint& q = sim.track().points[0];
  sim.debug_translate_car(20 * std::cos(q.beta), 20 * std::sin(q.beta));
  sim.step(0, 0, 0);
  sim.state(s);
  EXPECT_NEAR(s[8], 20.0f, 1.0f);
  for (int k = 0; k < 4; ++k) EXPECT_EQ(s[31 + k], 1.0f);
}

TEST(SimSemantics, LockingTheWheelsLeavesSkidParticles) {
  CarRacingSim sim;
  lock_the_wheels(sim);
  ASSERT_GT(sim.num_particles(), 0);
  EXPECT_LE(sim.num_particles(), MAX_PARTICLES);
  const SkidParticle& p = sim.particle(0);
  EXPECT_GE(p.count, 2);
  // A new particle starts with two coincident points (pybox2d's live position reference).
  EXPECT_EQ(p.poly[0], p.poly[1]);
  EXPECT_EQ(p.color, p.grass ? (std::array<double, 3>{102, 102, 0}) : (std::array<double, 3>{0, 0, 0}));
}

TEST(SimSemantics, ResetClearsTheSkidParticles) {
  CarRacingSim sim;
  lock_the_wheels(sim);
  ASSERT_GT(sim.num_particles(), 0);
  sim.reset(0);
  EXPECT_EQ(sim.num_particles(), 0);
}

TEST(SimSemantics, ResetVisitsTilesZeroAndOne) {
  CarRacingSim sim;
  for (uint64_t seed = 0; seed < 30; ++seed) {
    sim.reset(seed);
    EXPECT_EQ(sim.tile_visited_count(), 2) << seed;
    EXPECT_TRUE(sim.tile_visited(0) && sim.tile_visited(1)) << seed;
    EXPECT_EQ(sim.reward(), 2000.0 / sim.num_tiles()) << seed;
  }
}

TEST(SimSemantics, DomainRandomizationUnseededResetUsesBufferedHalf) {
  SimOptions opts;
  opts.domain_randomize = true;
  CarRacingSim sim(opts);
  sim.reset(7);
  sim.reset();
  // Expected stream: DR draws, track, DR draws (integers(3) from the buffered upper half), track.
  NumpyRng rng(7);
  for (int k = 0; k < 6; ++k) rng.uniform(0, 210);
  rng.integers(3);
  track_from(rng);
  ASSERT_TRUE(rng.has_uint32());
  std::array<double, 3> road{}, bg{};
  for (double& c : road) c = rng.uniform(0, 210);
  for (double& c : bg) c = rng.uniform(0, 210);
  const int64_t idx = rng.integers(3);
  EXPECT_FALSE(rng.has_uint32());
  bg[idx] += 20;
  EXPECT_EQ(sim.road_color(), road);
  EXPECT_EQ(sim.grass_color(), bg);
  EXPECT_TRUE(same_points(sim.track(), track_from(rng)));
}

TEST(SimSemantics, UnseededFirstResetUsesOsEntropy) {
  CarRacingSim sim;
  EXPECT_EQ(sim.rng(), nullptr);
  sim.reset();
  ASSERT_NE(sim.rng(), nullptr);
  EXPECT_GT(sim.num_tiles(), 100);
  EXPECT_GE(sim.tile_visited_count(), 1);  // a random seed: normally 2, not guaranteed
}

// End to end: a pure-pursuit driver on the state vector completes a real lap through the contact
// listener (all tiles visited -> terminated with lap_finished), well within the TimeLimit.
TEST(SimSemantics, StateVectorDriverFinishesALap) {
  CarRacingSim sim;
  sim.reset(1);
  std::array<float, STATE_DIM> s{};
  double total = 0;
  StepResult r;
  int k = 0;
  for (; k < 1000; ++k) {
    sim.state(s);
    const float steer = std::clamp(2.0f * std::atan2(s[14], s[15]), -1.0f, 1.0f);             // ahead point 2
    const float target = 60.0f - 35.0f * std::min(1.0f, std::abs(std::atan2(s[22], s[23])));  // point 6
    r = sim.step(steer, s[0] < target ? 1.0f : 0.0f, s[0] > target + 4 ? 0.5f : 0.0f);
    total += r.reward;
    if (r.terminated || r.truncated) break;
  }
  EXPECT_TRUE(r.terminated);
  EXPECT_TRUE(r.lap_finished);
  EXPECT_FALSE(r.truncated);
  EXPECT_EQ(sim.tile_visited_count(), sim.num_tiles());
  EXPECT_GT(total, 900.0);
  EXPECT_NEAR(total, 1000.0 - 0.1 * (k + 1), 1e-6);
}
