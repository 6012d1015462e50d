// The car_racing plugin through the framework: loaded by name like a spec would, compared with the
// simulation core and the Gymnasium recordings; VecEnv determinism and autoreset; runner trace and bench.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "il/env.h"
#include "il/registry.h"
#include "il/stage.h"
#include "il/vec_env.h"
#include "il_test/support.h"
#include "render/renderer.h"
#include "sim/car_racing_sim.h"
#include "test_sim_common.h"

namespace fs = std::filesystem;

namespace car_racing::test {
namespace {

using il::test::registry;
using il::test::TempDir;

il::ComponentSpec spec(std::initializer_list<std::pair<const char*, il::Value>> overrides = {}) {
  il::ComponentSpec s;
  s.plugin = "car_racing";
  s.kind = il::PluginKind::Env;
  for (const auto& d : registry().get("car_racing").schema.params()) s.params.set(d.name, d.default_value);
  for (const auto& [k, v] : overrides) s.params.set(k, v);
  return s;
}

std::shared_ptr<il::Env> make_env(std::initializer_list<std::pair<const char*, il::Value>> overrides = {}) {
  return registry().create_as<il::Env>(spec(overrides));
}

// One env with its own observation buffer.
struct Slot {
  std::shared_ptr<il::Env> env;
  il::ObservationBatch batch;
  il::Observation obs;
  il::Info info;
  explicit Slot(std::shared_ptr<il::Env> e) : env(std::move(e)), batch(env->observation_space(), 1), obs(batch.at(0)) {}
  uint8_t* pixels() { return batch.part<uint8_t>("pixels"); }
  const float* state() { return batch.part<float>("state"); }
  void reset(std::optional<uint64_t> seed) { env->reset(seed, obs, info); }
  il::StepResult step(std::vector<float> a) { return env->step(a, obs, info); }
};

std::vector<float> action_at(int k) {  // the reference schedule (README "Action sequence")
  if (k < 50) return {0.0f, 1.0f, 0.0f};
  if (k < 100) return {-0.5f, 0.5f, 0.0f};
  if (k < 150) return {0.5f, 0.3f, 0.0f};
  if (k < 200) return {0.0f, 0.0f, 0.8f};
  return {0.3f, 0.6f, 0.0f};
}

std::vector<uint8_t> load_png(const std::string& path) {
  cv::Mat m = cv::imread(path, cv::IMREAD_COLOR);
  if (m.empty()) throw std::runtime_error("cannot read " + path);
  std::vector<uint8_t> out(static_cast<std::size_t>(m.rows) * m.cols * 3);
  for (int y = 0; y < m.rows; ++y)
    for (int x = 0; x < m.cols; ++x)
      for (int c = 0; c < 3; ++c)
        out[(static_cast<std::size_t>(y) * m.cols + x) * 3 + c] = m.at<cv::Vec3b>(y, x)[2 - c];
  return out;
}

// Pixels outside the HUD score glyphs (rows 86-93, columns 0-26; no reference font) that differ.
int diff_outside_score(const uint8_t* a, const uint8_t* b) {
  int n = 0;
  for (int y = 0; y < 96; ++y)
    for (int x = 0; x < 96; ++x) {
      if (y >= 86 && y <= 93 && x <= 26) continue;
      const int i = (y * 96 + x) * 3;
      n += a[i] != b[i] || a[i + 1] != b[i + 1] || a[i + 2] != b[i + 2];
    }
  return n;
}

TEST(EnvPlugin, DocumentsItsParametersAndEveryStateComponent) {
  const auto& p = registry().get("car_racing");
  EXPECT_EQ(p.kind(), il::PluginKind::Env);
  for (const char* name : {"lap_complete_percent", "domain_randomize", "continuous", "max_episode_steps"}) {
    const il::ParamDef* d = p.schema.find(name);
    ASSERT_NE(d, nullptr) << name;
    EXPECT_FALSE(d->doc.empty()) << name;
  }
  EXPECT_EQ(std::get<double>(p.schema.find("lap_complete_percent")->default_value), 0.95);
  EXPECT_EQ(std::get<int64_t>(p.schema.find("max_episode_steps")->default_value), 1000);
  ASSERT_NE(p.descriptor->details, nullptr);
  const std::string details = p.descriptor->details;
  for (const auto& n : state_names()) EXPECT_NE(details.find(std::string(n)), std::string::npos) << n;
}

TEST(EnvPlugin, ObservesPixelsAndStateAndActsInTheContinuousBox) {
  auto env = make_env();
  EXPECT_EQ(env->observation_space().at("pixels").box.str(), "Box(0, 255, (96, 96, 3), uint8)");
  EXPECT_EQ(env->observation_space().at("state").box.numel(), STATE_DIM);
  EXPECT_EQ(env->action_space().str(), make_env()->action_space().str());
  EXPECT_FALSE(env->action_space().discrete);
  EXPECT_EQ(env->action_space().box.low, (std::vector<float>{-1, 0, 0}));
  EXPECT_EQ(env->action_space().box.high, (std::vector<float>{1, 1, 1}));
}

TEST(EnvPlugin, DiscreteVariantHasFiveActions) {
  auto disc = make_env({{"continuous", false}});
  EXPECT_TRUE(disc->action_space().discrete);
  EXPECT_EQ(disc->action_space().n, 5);
}

// The plugin is the sim plus bookkeeping: rewards, flags and state vectors are the sim's, bit for bit.
TEST(EnvPlugin, ResetAndStepMatchTheSimulation) {
  Slot s(make_env());
  CarRacingSim sim;
  s.reset(3);
  sim.reset(3);
  std::array<float, STATE_DIM> st{};
  sim.state(st);
  EXPECT_EQ(0, std::memcmp(st.data(), s.state(), sizeof st));
  EXPECT_TRUE(s.info.items().empty());  // Gymnasium's reset info is {}
  for (int k = 0; k < 120; ++k) {
    auto a = action_at(k);
    il::StepResult r = s.step(a);
    StepResult q = sim.step(a[0], a[1], a[2]);
    ASSERT_EQ(r.reward, q.reward) << k;
    ASSERT_EQ(r.terminated, q.terminated) << k;
    ASSERT_EQ(r.truncated, q.truncated) << k;
    sim.state(st);
    ASSERT_EQ(0, std::memcmp(st.data(), s.state(), sizeof st)) << k;
    EXPECT_EQ(s.info.get("tiles_visited").value_or(-1), sim.tile_visited_count());
  }
  auto j = nlohmann::json::parse(s.env->trace_json("step"));
  EXPECT_EQ(j["tile_visited_count"], sim.tile_visited_count());
  EXPECT_EQ(j["hull_position"][0].get<double>(), static_cast<double>(sim.hull().x));
  EXPECT_EQ(j["reward_accumulated"].get<double>(), sim.reward());
}

TEST(EnvPlugin, FramesEqualGymnasiumOutsideTheScore) {
  Slot s(make_env());
  for (int seed = 0; seed < 5; ++seed) {
    s.reset(seed);
    auto ref = load_png(ref_dir(seed) + "/frames/reset.png");
    EXPECT_EQ(diff_outside_score(s.pixels(), ref.data()), 0) << "reset, seed " << seed;
    s.step(action_at(0));  // step 0 physics equals the reference exactly, so does its frame
    ref = load_png(ref_dir(seed) + "/frames/step_000.png");
    EXPECT_EQ(diff_outside_score(s.pixels(), ref.data()), 0) << "step 0, seed " << seed;
  }
}

// With physics = pybox2d the car moves exactly as in Gymnasium, so every recorded frame (steps 0, 1,
// 10, 50, 100, 200, 299) equals Gymnasium's outside the score glyphs.
TEST(EnvPlugin, Pybox2dPhysicsFramesEqualGymnasiumAtEveryRecordedStep) {
  Slot s(make_env({{"physics", il::Value(std::string("pybox2d"))}}));
  for (int seed = 0; seed < 5; ++seed) {
    s.reset(seed);
    for (int k = 0; k < 300; ++k) {
      s.step(action_at(k));
      char name[32];
      std::snprintf(name, sizeof(name), "/frames/step_%03d.png", k);
      const std::string png = ref_dir(seed) + name;
      if (!fs::exists(png)) continue;
      const auto ref = load_png(png);
      EXPECT_EQ(diff_outside_score(s.pixels(), ref.data()), 0) << "seed " << seed << ", " << name;
    }
  }
}

TEST(EnvPlugin, PixelsSkippedWhenOnlyStateRequestedAndCorrectWhenRequestedAgain) {
  Slot lazy(make_env()), full(make_env());
  lazy.env->request_parts({"state"});
  std::memset(lazy.pixels(), 0xab, 96 * 96 * 3);
  lazy.reset(1);
  full.reset(1);
  for (int k = 0; k < 30; ++k) {
    lazy.step(action_at(k));
    full.step(action_at(k));
  }
  for (int i = 0; i < 96 * 96 * 3; ++i) ASSERT_EQ(lazy.pixels()[i], 0xab) << "pixels were rendered";
  EXPECT_EQ(0, std::memcmp(lazy.state(), full.state(), STATE_DIM * sizeof(float)));
  lazy.env->request_parts({"pixels", "state"});
  lazy.step(action_at(30));
  full.step(action_at(30));
  EXPECT_EQ(0, std::memcmp(lazy.pixels(), full.pixels(), 96 * 96 * 3));
}

TEST(EnvPlugin, StepBeforeResetIsAnError) {
  Slot c(make_env());
  EXPECT_THROW(c.step({0, 1, 0}), il::Error);  // before reset
}

TEST(EnvPlugin, NonFiniteOrWrongSizeContinuousActionsAreErrors) {
  const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
  Slot c(make_env());
  c.reset(0);
  EXPECT_THROW(c.step({nan, 1, 0}), il::Error);
  EXPECT_THROW(c.step({0, inf, 0}), il::Error);
  EXPECT_THROW(c.step({0, 1}), il::Error);
  EXPECT_THROW(c.step({0, 1, 0, 0}), il::Error);
}

TEST(EnvPlugin, ContinuousActionsOutsideTheBoxAreAccepted) {
  Slot c(make_env());
  c.reset(0);
  EXPECT_NO_THROW(c.step({2.0f, 1.5f, -1.0f}));  // out of the box: not clipped, not rejected (Gymnasium)
}

TEST(EnvPlugin, InvalidDiscreteActionsAreErrors) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  Slot d(make_env({{"continuous", false}}));
  d.reset(0);
  for (float bad : {5.0f, -1.0f, 2.5f, nan}) EXPECT_THROW(d.step({bad}), il::Error) << bad;
  EXPECT_THROW(d.step({1, 2}), il::Error);
}

TEST(EnvPlugin, EveryDiscreteActionIsAccepted) {
  Slot d(make_env({{"continuous", false}}));
  d.reset(0);
  for (float ok : {0.0f, 1.0f, 2.0f, 3.0f, 4.0f}) EXPECT_NO_THROW(d.step({ok}));
}

TEST(EnvPlugin, DiscreteActionsMatchTheSimulation) {
  Slot s(make_env({{"continuous", false}}));
  CarRacingSim sim;
  s.reset(2);
  sim.reset(2);
  std::array<float, STATE_DIM> st{};
  for (int k = 0; k < 60; ++k) {
    const int a = (k / 7) % 5;
    EXPECT_EQ(s.step({static_cast<float>(a)}).reward, sim.step_discrete(a).reward);
    sim.state(st);
    ASSERT_EQ(0, std::memcmp(st.data(), s.state(), sizeof st)) << k;
  }
}

TEST(EnvPlugin, TruncatesAfter1000StepsByDefaultReportingNoLapAndSomeTiles) {
  Slot s(make_env());
  s.env->request_parts({"state"});
  s.reset(0);
  for (int k = 1; k <= 1000; ++k) {
    il::StepResult r = s.step({0.0f, 0.0f, 0.0f});  // standing still: no termination
    ASSERT_EQ(r.truncated, k == 1000) << k;
    ASSERT_FALSE(r.terminated);
  }
  EXPECT_EQ(s.info.get("lap_finished").value_or(-1), 0.0);
  EXPECT_GT(s.info.get("tile_fraction").value_or(-1), 0.0);
}

TEST(EnvPlugin, MaxEpisodeStepsSetsTheTruncationStep) {
  Slot short_ep(make_env({{"max_episode_steps", int64_t{5}}}));
  short_ep.reset(0);
  for (int k = 1; k <= 5; ++k) EXPECT_EQ(short_ep.step({0, 1, 0}).truncated, k == 5);
}

TEST(EnvPlugin, TimeLimitCounterRestartsWithTheEpisode) {
  Slot short_ep(make_env({{"max_episode_steps", int64_t{5}}}));
  short_ep.reset(0);
  for (int k = 1; k <= 5; ++k) short_ep.step({0, 1, 0});
  short_ep.reset(std::nullopt);  // the TimeLimit counter restarts with the episode
  EXPECT_FALSE(short_ep.step({0, 1, 0}).truncated);
}

// A seed whose reset step touches tile 1 before tile 0: with lap_complete_percent 0 that finishes
// the "lap" during reset, so the first step terminates (lap_finished = 1).
uint64_t seed_terminating_at_step0() {
  SimOptions o;
  o.lap_complete_percent = 0;
  CarRacingSim sim(o);
  for (uint64_t s = 0; s < 200; ++s) {
    sim.reset(s);
    if (sim.new_lap()) return s;
  }
  return UINT64_MAX;
}

// Steps a VecEnv and returns everything it produced, flattened.
std::vector<double> vec_trace(int threads, const std::vector<std::string>& parts, int steps) {
  il::EnvFactory f(registry(), spec({{"max_episode_steps", int64_t{40}}}));
  il::VecEnv v(f, 3, threads, parts);
  v.reset(100);
  std::vector<double> out;
  std::vector<float> a(9);
  for (int t = 0; t < steps; ++t) {
    for (int i = 0; i < 3; ++i) {
      a[3 * i] = static_cast<float>(std::sin(0.05 * t + i));
      a[3 * i + 1] = 0.7f;
      a[3 * i + 2] = 0.0f;
    }
    v.step(a);
    for (int i = 0; i < 3; ++i) {
      out.push_back(v.rewards()[i]);
      out.push_back(v.terminated(i) + 2 * v.truncated(i) + 4 * v.was_reset(i));
    }
    for (const auto& p : v.observation_space().parts) {
      const int pi = v.observations().index(p.name);
      const uint8_t* d = v.observations().part_data(pi);
      uint64_t h = 1469598103934665603ull;  // FNV-1a of the whole part
      for (std::size_t k = 0; k < p.box.bytes() * 3; ++k) h = (h ^ d[k]) * 1099511628211ull;
      out.push_back(static_cast<double>(h >> 12));
    }
  }
  return out;
}

TEST(EnvPlugin, VecEnvSameResultsForOneAndTwoThreads) {
  EXPECT_EQ(vec_trace(1, {}, 100), vec_trace(2, {}, 100));
  EXPECT_EQ(vec_trace(1, {"state"}, 300), vec_trace(2, {"state"}, 300));
}

TEST(EnvPlugin, VecEnvCopyMatchesAHandDrivenEnvThroughAnAutoresetAtTruncation) {
  il::EnvFactory f(registry(), spec({{"max_episode_steps", int64_t{10}}}));
  il::VecEnv v(f, 2, 2);
  v.reset(7);
  Slot ref(make_env({{"max_episode_steps", int64_t{10}}}));  // copy 1 by hand: seed 7 + 1
  ref.reset(8);
  std::vector<float> a = {0.1f, 0.8f, 0.0f, 0.1f, 0.8f, 0.0f};
  for (int t = 1; t <= 10; ++t) {
    v.step(a);
    il::StepResult r = ref.step({0.1f, 0.8f, 0.0f});
    EXPECT_EQ(v.truncated(1), t == 10);
    EXPECT_EQ(v.rewards()[1], r.reward);
  }
  EXPECT_EQ(v.info(1).get("lap_finished").value_or(-1), 0.0);
  auto fin = v.take_finished();
  ASSERT_EQ(fin.size(), 2u);
  EXPECT_EQ(fin[0].length, 10);
  EXPECT_FALSE(fin[0].terminated);
  // The final observation is the 10th step's; the next step is the reset step.
  EXPECT_EQ(0, std::memcmp(v.observations().part<uint8_t>("pixels") + 96 * 96 * 3, ref.pixels(), 96 * 96 * 3));
  v.step(a);
  ref.reset(std::nullopt);  // autoreset continues the copy's own random stream
  EXPECT_TRUE(v.was_reset(1));
  EXPECT_EQ(v.rewards()[1], 0.0);
  EXPECT_FALSE(v.truncated(1) || v.terminated(1));
  EXPECT_EQ(0, std::memcmp(v.observations().part<uint8_t>("pixels") + 96 * 96 * 3, ref.pixels(), 96 * 96 * 3));
  EXPECT_EQ(0, std::memcmp(v.observations().part<float>("state") + STATE_DIM, ref.state(), STATE_DIM * sizeof(float)));
  v.step(a);
  EXPECT_FALSE(v.was_reset(1));
  EXPECT_EQ(v.rewards()[1], ref.step({0.1f, 0.8f, 0.0f}).reward);
}

TEST(EnvPlugin, VecEnvCopyMatchesAHandDrivenEnvThroughAnAutoresetAtTermination) {
  const uint64_t seed = seed_terminating_at_step0();
  ASSERT_NE(seed, UINT64_MAX) << "no seed in 0..199 visits tile 0 second during reset";
  auto s = spec({{"lap_complete_percent", 0.0}});
  il::EnvFactory f(registry(), s);
  il::VecEnv v(f, 1, 1, {"state"});
  v.reset(seed);
  Slot ref(registry().create_as<il::Env>(s));
  ref.env->request_parts({"state"});
  ref.reset(seed);
  std::vector<float> a = {0.0f, 1.0f, 0.0f};
  v.step(a);
  il::StepResult r = ref.step(a);
  EXPECT_TRUE(v.terminated(0));
  EXPECT_TRUE(r.terminated);
  EXPECT_EQ(v.info(0).get("lap_finished").value_or(-1), 1.0);
  auto fin = v.take_finished();
  ASSERT_EQ(fin.size(), 1u);
  EXPECT_TRUE(fin[0].terminated);
  EXPECT_EQ(fin[0].length, 1);
  v.step(a);
  ref.reset(std::nullopt);
  EXPECT_TRUE(v.was_reset(0));
  EXPECT_EQ(v.rewards()[0], 0.0);
  EXPECT_EQ(0, std::memcmp(v.observations().part<float>("state"), ref.state(), STATE_DIM * sizeof(float)));
}

// `runner trace` writes the recordings' layout; compare it with seed 0's recording field by field.
TEST(EnvPlugin, TraceMatchesTheReferenceForSeed0) {
  TempDir tmp;
  const std::string ref = ref_dir(0);
  const std::string cmd = il::test::runner() + " trace car_racing --seed 0 --schedule " + ref +
                          "/trajectory.json --out " + tmp.path.string() + " > /dev/null";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  const auto got_track = load_json((tmp.path / "track.json").string());
  const auto ref_track = load_json(ref + "/track.json");
  ASSERT_EQ(got_track["num_tiles"], ref_track["num_tiles"]);
  ASSERT_EQ(got_track["track"].size(), ref_track["track"].size());
  for (size_t i = 0; i < ref_track["track"].size(); ++i)
    for (size_t c = 0; c < 4; ++c)
      ASSERT_EQ(got_track["track"][i][c].get<double>(), ref_track["track"][i][c].get<double>()) << "tile " << i;

  const auto got = load_json((tmp.path / "trajectory.json").string())["steps"];
  const auto want = load_json(ref + "/trajectory.json")["steps"];
  ASSERT_EQ(got.size(), 300u);
  ASSERT_EQ(got.size(), want.size());
  // Step 0 is bit-exact; later steps drift by Box2D 2.4 vs 2.3 float rounding (docs/car_racing.md §13.1), so
  // positions are compared within 0.1 mm for the first 50 steps and tile counts over the whole drive.
  EXPECT_EQ(got[0]["hull_position"], want[0]["hull_position"]);
  for (size_t k = 0; k < 50; ++k) {
    const double dx = got[k]["hull_position"][0].get<double>() - want[k]["hull_position"][0].get<double>();
    const double dy = got[k]["hull_position"][1].get<double>() - want[k]["hull_position"][1].get<double>();
    EXPECT_LT(std::hypot(dx, dy), 1e-4) << "step " << k;
  }
  for (size_t k = 0; k < got.size(); ++k)
    EXPECT_EQ(got[k]["tile_visited_count"], want[k]["tile_visited_count"]) << "step " << k;
  for (const char* f : {"reset", "step_000"}) {
    const auto a = load_png((tmp.path / "frames" / (std::string(f) + ".png")).string());
    const auto b = load_png(ref + "/frames/" + f + ".png");
    EXPECT_EQ(diff_outside_score(a.data(), b.data()), 0) << f;
  }
}

TEST(EnvPlugin, TraceCommandTracesAnotherEnvFromASchedule) {
  TempDir tmp;
  const fs::path sched = tmp.path / "schedule.json";
  std::ofstream(sched) << R"({"num_steps": 20, "action_schedule": [[0, 9, 1.0, 0.0], [10, 19, 0.0, -1.0]]})";
  const std::string cmd = il::test::runner() + " trace point_mass --seed 1 --schedule " + sched.string() + " --out " +
                          (tmp.path / "pm").string() + " > /dev/null 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  const auto traj = load_json((tmp.path / "pm" / "trajectory.json").string());
  ASSERT_GE(traj["steps"].size(), 1u);
  EXPECT_EQ(traj["steps"][0]["action"], nlohmann::json::parse("[1.0, 0.0]"));
}

TEST(EnvPlugin, BenchCommandReportsItsThroughputAsJson) {
  TempDir tmp;
  const fs::path out = tmp.path / "bench.json";
  const std::string bench = il::test::runner() +
                            " bench car_racing --obs state --envs 2 --threads 2 --steps 200 --resets 4 > " +
                            out.string();
  ASSERT_EQ(std::system(bench.c_str()), 0);
  std::ifstream in(out);
  const auto j = nlohmann::json::parse(in);
  for (const char* k : {"steps_per_s", "resets_per_s", "obs", "envs", "threads"}) EXPECT_TRUE(j.contains(k)) << k;
  EXPECT_EQ(j["obs"], "state");
  EXPECT_EQ(j["envs"], 2);
  EXPECT_GT(j["steps_per_s"].get<double>(), 0);
  // The default workload (--actions drive) is the box the env declares: the runner names no env.
  EXPECT_EQ(j["actions"], "drive");
  EXPECT_EQ(j["action_source"], "the env's typical_action_box()");
  // The env measures its phases: the per-step split has them and the rest, adding up to the total.
  const auto& split = j["step_time_us"];
  EXPECT_GT(split["physics"].get<double>(), 0) << split;
  EXPECT_GE(split["render"].get<double>(), 0) << split;  // state only: the frames of resets at most
  EXPECT_GE(split["other"].get<double>(), 0) << split;
  EXPECT_LE(split["physics"].get<double>() + split["render"].get<double>(), split["total"].get<double>() * 1.05)
      << split;
}

}  // namespace
}  // namespace car_racing::test
