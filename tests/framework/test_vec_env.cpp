// Vector env: next-step autoreset, episode statistics, results independent of thread count.
#include <gtest/gtest.h>

#include <cmath>

#include "il/registry.h"
#include "il/vec_env.h"
#include "il_test/support.h"

namespace fs = std::filesystem;
using namespace il::test;

namespace {

il::ComponentSpec point_mass(il::PluginRegistry& reg, int64_t max_steps) {
  il::ComponentSpec spec;
  spec.plugin = "point_mass";
  spec.kind = il::PluginKind::Env;
  for (const auto& d : reg.get("point_mass").schema.params()) spec.params.set(d.name, d.default_value);
  spec.params.set("max_steps", max_steps);
  return spec;
}

}  // namespace

TEST(VecEnv, TruncatedCopiesResetOnTheNextStepWithZeroReward) {
  il::PluginRegistry reg({plugin_dir()});
  il::EnvFactory f(reg, point_mass(reg, 5));
  il::VecEnv v(f, 3, 2);
  v.reset(7);
  std::vector<float> zero(6, 0.0f);
  for (int t = 0; t < 4; ++t) {
    v.step(zero);
    for (int i = 0; i < 3; ++i) EXPECT_FALSE(v.truncated(i) || v.was_reset(i));
  }
  v.step(zero);  // 5th step: truncated, final observation returned
  for (int i = 0; i < 3; ++i) EXPECT_TRUE(v.truncated(i));
  auto fin = v.take_finished();
  ASSERT_EQ(fin.size(), 3u);
  EXPECT_EQ(fin[0].length, 5);
  v.step(zero);  // the reset step: action ignored, reward 0
  for (int i = 0; i < 3; ++i) {
    EXPECT_TRUE(v.was_reset(i));
    EXPECT_FALSE(v.truncated(i));
    EXPECT_EQ(v.rewards()[i], 0.0);
  }
  v.step(zero);
  EXPECT_FALSE(v.was_reset(0));
  EXPECT_TRUE(v.take_finished().empty());
}

TEST(VecEnv, AutoresetAtTerminationCountsTheEpisode) {
  il::PluginRegistry reg({plugin_dir()});
  il::ComponentSpec spec = point_mass(reg, 200);
  spec.params.set("goal_radius", 2.0);  // reached at once: terminates on the first step
  il::EnvFactory f(reg, spec);
  il::VecEnv v(f, 2, 1);
  v.reset(0);
  std::vector<float> a(4, 0.0f);
  v.step(a);
  EXPECT_TRUE(v.terminated(0));
  EXPECT_EQ(v.info(0).get("success").value_or(-1), 1.0);
  auto fin = v.take_finished();
  ASSERT_EQ(fin.size(), 2u);
  EXPECT_TRUE(fin[0].terminated);
  v.step(a);
  EXPECT_TRUE(v.was_reset(0));
}

TEST(VecEnv, SameResultsForOneAndTwoThreads) {
  il::PluginRegistry reg({plugin_dir()});
  il::EnvFactory f(reg, point_mass(reg, 30));
  auto run = [&](int threads) {
    il::VecEnv v(f, 5, threads);
    v.reset(42);
    std::vector<double> trace;
    std::vector<float> a(10);
    for (int t = 0; t < 100; ++t) {
      for (std::size_t k = 0; k < a.size(); ++k) a[k] = static_cast<float>(std::sin(0.1 * t + static_cast<double>(k)));
      v.step(a);
      const float* s = v.observations().part<float>("state");
      for (int k = 0; k < 5 * 6; ++k) trace.push_back(s[k]);
      for (int i = 0; i < 5; ++i) trace.push_back(v.rewards()[i]);
    }
    return trace;
  };
  EXPECT_EQ(run(1), run(2));
}
