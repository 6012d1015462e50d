// A plugin author's traps (issue 14.6): a policy that does not fit its env is a spec error before
// anything runs, naming the stage key and what the env offers; a policy writing more actions than
// the env has is an error, never an out-of-bounds write; a malformed Box is refused by name.
#include <gtest/gtest.h>

#include <algorithm>

#include "il/env.h"
#include "il/policy.h"
#include "il/rollout.h"
#include "il/spec.h"
#include "il/stage.h"
#include "il_test/support.h"

namespace {

using il::test::TempDir;

// The build's plugins plus the trap plugins (tests/framework/trap_plugins).
il::PluginRegistry& traps() {
  static il::PluginRegistry reg({il::test::plugin_dir(), IL_TEST_TRAP_PLUGIN_DIR});
  return reg;
}

// load_spec's errors (it is what `runner validate` and `runner SPEC` call), or none.
std::vector<il::SpecError> spec_errors(const std::string& yaml) {
  TempDir d;
  il::test::write_text(d / "spec.yaml", yaml);
  try {
    il::load_spec(d / "spec.yaml", {}, traps());
  } catch (const il::SpecErrors& e) {
    return e.errors();
  }
  return {};
}

std::string all(const std::vector<il::SpecError>& errors) {
  std::string s;
  for (const auto& e : errors) s += e.key() + ": " + e.message() + "\n";
  return s;
}

TEST(SpecCheck, PolicyReadingAPartTheEnvLacksIsASpecErrorNamingTheStageKeyAndTheParts) {
  auto errors = spec_errors(R"(experiment: t
env: {plugin: point_mass}
stages: [demos, evaluate]
demos: {plugin: collect, policy: {plugin: reach_controller}, seeds: "0:2"}
evaluate: {plugin: evaluator, policy: {plugin: linear, observation: pixels}, seeds: "0:2"}
)");
  ASSERT_EQ(errors.size(), 1u) << all(errors);
  EXPECT_EQ(errors[0].key(), "evaluate.policy");
  EXPECT_EQ(errors[0].loc().line, 5) << "the policy's line in the spec";
  EXPECT_NE(errors[0].message().find("state"), std::string::npos) << "names the part the env offers: " << all(errors);
  EXPECT_NE(errors[0].message().find("point_mass"), std::string::npos) << all(errors);
}

TEST(SpecCheck, TheRunnerStopsBeforeTheFirstStageWhenALaterStageDoesNotFit) {
  TempDir d;
  il::test::write_text(d / "spec.yaml", R"(experiment: t
env: {plugin: point_mass, max_steps: 20}
stages: [demos, evaluate]
demos: {plugin: collect, policy: {plugin: reach_controller}, seeds: "0:2"}
evaluate: {plugin: evaluator, policy: {plugin: linear, observation: pixels}, seeds: "0:2"}
)");
  auto r = il::test::run_runner(il::test::shell_quote((d / "spec.yaml").string()) + " --run-dir " +
                                il::test::shell_quote((d / "run").string()));
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("evaluate.policy"), std::string::npos) << r.output;
  EXPECT_FALSE(std::filesystem::exists(d / "run")) << "nothing ran, nothing was written";
}

TEST(SpecCheck, DefaultBcLearnerOnAStateOnlyEnvIsFoundAtValidation) {
  const auto plugins = traps().available();  // a copy: begin() and end() of one vector
  if (std::find(plugins.begin(), plugins.end(), "bc") == plugins.end() ||
      std::find(plugins.begin(), plugins.end(), "cnn") == plugins.end())
    GTEST_SKIP() << "bc/cnn are not built (no torch)";
  // bc.policy defaults to cnn on pixels; bc reads @demos/dataset, recorded in point_mass.
  auto errors = spec_errors(R"(experiment: t
env: {plugin: point_mass}
stages: [demos, bc]
demos: {plugin: collect, policy: {plugin: reach_controller}, seeds: "0:2"}
bc: {plugin: bc, dataset: "@demos/dataset"}
)");
  ASSERT_EQ(errors.size(), 1u) << all(errors);
  EXPECT_EQ(errors[0].key(), "bc.policy");
  EXPECT_NE(errors[0].message().find("pixels"), std::string::npos) << all(errors);
  EXPECT_NE(errors[0].message().find("state"), std::string::npos) << all(errors);
}

TEST(SpecCheck, APolicyWritingTwoActionsIntoAOneDimensionalEnvIsASpecError) {
  // reach_controller accepts trap_env's 6-value state and writes point_mass's 2 actions.
  auto errors = spec_errors(R"(experiment: t
env: {plugin: trap_env, action_dim: 1}
stages: [evaluate]
evaluate: {plugin: evaluator, policy: {plugin: reach_controller}, seeds: "0:2"}
)");
  ASSERT_EQ(errors.size(), 1u) << all(errors);
  EXPECT_EQ(errors[0].key(), "evaluate.policy");
  EXPECT_NE(errors[0].message().find("wrote 2 action values for 1 observation"), std::string::npos) << all(errors);
  EXPECT_TRUE(spec_errors(R"(experiment: t
env: {plugin: trap_env, action_dim: 2}
stages: [evaluate]
evaluate: {plugin: evaluator, policy: {plugin: reach_controller}, seeds: "0:2"}
)")
                  .empty());
}

namespace {

// trap_env with `action_dim` actions (one low bound) whose step `fail_step` throws (0: none).
il::ComponentSpec trap_env(int64_t action_dim, int64_t fail_step = 0) {
  il::ComponentSpec env;
  env.plugin = "trap_env";
  env.kind = il::PluginKind::Env;
  env.params.set("action_dim", action_dim);
  env.params.set("low_values", int64_t{1});
  env.params.set("fail_step", fail_step);
  return env;
}

// reach_controller (2 actions, whatever the env declares) acting in envs.
std::shared_ptr<il::Policy> reach_controller_in(const il::EnvFactory& envs) {
  il::ComponentSpec pol;
  pol.plugin = "reach_controller";
  pol.kind = il::PluginKind::Policy;
  pol.params.set("kp", 3.0);
  pol.params.set("kd", 1.5);
  return traps().create_as<il::Policy>(pol, {&envs.observation_space(), &envs.action_space(), 0});
}

}  // namespace

TEST(SpecCheck, AtRunTimeAWrongActionSizeIsAnErrorNotAnOverrun) {
  il::EnvFactory envs(traps(), trap_env(1));
  auto policy = reach_controller_in(envs);
  il::RolloutOptions ro;
  ro.parallel_envs = 3;
  try {
    il::run_episodes(*policy, envs, {0, 1, 2}, ro);
    FAIL() << "a 2-action policy ran in a 1-action env";
  } catch (const il::Error& e) {
    EXPECT_NE(std::string(e.what()).find("policy 'reach_controller' wrote 6 action values for 3 observation(s)"),
              std::string::npos)
        << e.what();
  }
}

TEST(SpecCheck, AnEnvThatThrowsInARolloutSteppedOnSeveralThreadsIsTheRolloutsError) {
  auto run = [](int64_t fail_step) {
    il::EnvFactory envs(traps(), trap_env(2, fail_step));
    auto policy = reach_controller_in(envs);
    il::RolloutOptions ro;
    ro.parallel_envs = 4;
    ro.threads = 3;
    return il::run_episodes(*policy, envs, {0, 1, 2, 3, 4, 5}, ro);
  };
  try {
    run(3);
    FAIL() << "a step that throws was not reported";
  } catch (const il::Error& e) {
    EXPECT_STREQ(e.what(), "trap_env: step 3 fails");
  }
  // The next rollout in the process steps normally: every episode runs its 5 steps.
  auto episodes = run(0);
  ASSERT_EQ(episodes.size(), 6u);
  for (const auto& e : episodes) EXPECT_EQ(e.length, 5);
}

TEST(SpecCheck, GuardedActionsRefuseAPolicyThatWritesTooFew) {
  struct Half final : il::Policy {
    std::string observation_part() const override { return "state"; }
    void act(const il::ObservationBatch& obs, std::span<float> a, bool) override {
      for (int64_t i = 0; i < obs.size(); ++i) a[static_cast<std::size_t>(2 * i)] = 0;  // only the first value
    }
  } half;
  il::ObservationSpace space;
  space.parts.push_back({"state", il::Box{{6}, il::DType::Float32, {-1.0f}, {1.0f}}});
  il::ObservationBatch batch(space, 2);
  il::GuardedActions g;
  try {
    g.act(half, batch, 2, true);
    FAIL() << "a policy that wrote half of its actions passed";
  } catch (const il::Error& e) {
    EXPECT_NE(std::string(e.what()).find("left action value 1 of observation 0 unwritten"), std::string::npos)
        << e.what();
  }
}

TEST(SpecCheck, ABoxWithThreeLowValuesForTwoElementsIsRefusedNamingTheSpace) {
  il::ComponentSpec env;
  env.plugin = "trap_env";
  env.kind = il::PluginKind::Env;
  env.key_path = "env";
  env.params.set("action_dim", int64_t{2});
  env.params.set("low_values", int64_t{3});
  try {
    traps().create_as<il::Env>(env);
    FAIL() << "a malformed Box was accepted";
  } catch (const il::Error& e) {
    EXPECT_NE(std::string(e.what()).find("env 'trap_env': action space"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("'low' has 3 values for 2 elements"), std::string::npos) << e.what();
  }
  auto errors = spec_errors(R"(experiment: t
env: {plugin: trap_env, action_dim: 2, low_values: 3}
stages: [evaluate]
evaluate: {plugin: evaluator, policy: {plugin: reach_controller}, seeds: "0:2"}
)");
  ASSERT_EQ(errors.size(), 1u) << all(errors);
  EXPECT_EQ(errors[0].key(), "env");
  EXPECT_NE(errors[0].message().find("'low' has 3 values"), std::string::npos) << all(errors);
}

TEST(SpecCheck, CheckSpacesRefusesEmptyShapesInvertedBoundsAndDuplicateParts) {
  il::ActionSpace act;
  act.box = il::Box{{2}, il::DType::Float32, {-1.0f}, {1.0f}};
  il::ObservationSpace obs;
  obs.parts.push_back({"state", il::Box{{3}, il::DType::Float32, {-1.0f}, {1.0f}}});
  EXPECT_NO_THROW(il::check_spaces(obs, act, "env 'x'"));
  auto bad = obs;
  bad.parts[0].box.shape = {};
  EXPECT_THROW(il::check_spaces(bad, act, "env 'x'"), il::Error);
  bad = obs;
  bad.parts[0].box.low = {2.0f};
  EXPECT_THROW(il::check_spaces(bad, act, "env 'x'"), il::Error);
  bad = obs;
  bad.parts.push_back(bad.parts[0]);
  EXPECT_THROW(il::check_spaces(bad, act, "env 'x'"), il::Error);
  auto bad_act = act;
  bad_act.box.high = {};
  EXPECT_THROW(il::check_spaces(obs, bad_act, "env 'x'"), il::Error);
}

}  // namespace

namespace {

TEST(SpecCheck, RequireOneOfSaysWhetherBothOrNeitherWereSet) {
  il::Params p;
  p.set("policy", std::monostate{});
  p.set("checkpoint", std::monostate{});
  try {
    il::require_one_of(p, "policy", "checkpoint");
    FAIL();
  } catch (const il::Error& e) {
    EXPECT_NE(std::string(e.what()).find("give exactly one of 'policy' or 'checkpoint' (neither is set)"),
              std::string::npos)
        << e.what();
  }
  p.set("checkpoint", std::string("x"));
  EXPECT_NO_THROW(il::require_one_of(p, "policy", "checkpoint"));
  p.set("policy", std::string("y"));
  EXPECT_THROW(il::require_one_of(p, "policy", "checkpoint"), il::Error);
  // The same through a spec: the evaluator with both.
  auto errors = spec_errors(R"(experiment: t
env: {plugin: point_mass}
stages: [evaluate]
evaluate: {plugin: evaluator, policy: {plugin: reach_controller}, checkpoint: "/", seeds: "0:2"}
)");
  EXPECT_NE(all(errors).find("(both are set)"), std::string::npos) << all(errors);
}

}  // namespace
