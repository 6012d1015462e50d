// Spec parsing and every class of validation error (each message must name the file, the line
// and column, and the key path), command line overrides and seed lists.
#include <gtest/gtest.h>

#include "il/spec.h"
#include "il_test/support.h"

namespace fs = std::filesystem;
using namespace il::test;

using il::parse_spec;
using il::SpecErrors;

namespace {

const char* kGood = R"(experiment: demo
seed: 3
env:
  plugin: point_mass
  max_steps: 50
stages: [train, evaluate]
train:
  plugin: cem
  iterations: 2
evaluate:
  plugin: evaluator
  checkpoint: "@train/policy"
  seeds: "10:15"
)";

// Parses text expected to fail and returns the errors.
std::vector<il::SpecError> errors_of(const std::string& yaml, std::vector<std::string> overrides = {}) {
  il::PluginRegistry reg({plugin_dir()});
  try {
    parse_spec(yaml, "spec.yaml", overrides, reg);
  } catch (const SpecErrors& e) {
    return e.errors();
  }
  ADD_FAILURE() << "spec was accepted:\n" << yaml;
  return {};
}

std::string replace(std::string s, const std::string& from, const std::string& to) {
  auto p = s.find(from);
  EXPECT_NE(p, std::string::npos) << from;
  return s.replace(p, from.size(), to);
}

}  // namespace

TEST(Spec, ValidSpecResolvesDefaultsAndInheritsEnv) {
  il::PluginRegistry reg({plugin_dir()});
  auto spec = parse_spec(kGood, "spec.yaml", {}, reg);
  EXPECT_EQ(spec.experiment, "demo");
  EXPECT_EQ(spec.seed, 3);
  ASSERT_EQ(spec.stages.size(), 2u);
  const auto& train = spec.stages[0].component;
  EXPECT_EQ(train.plugin, "cem");
  EXPECT_EQ(train.params.get_int("iterations"), 2);
  EXPECT_EQ(train.params.get_int("population"), 32);  // default
  EXPECT_EQ(train.params.get_component("env").plugin, "point_mass");
  EXPECT_EQ(train.params.get_component("env").params.get_int("max_steps"), 50);
  EXPECT_EQ(train.params.get_component("policy").plugin, "linear");  // default component
  EXPECT_EQ(spec.stages[1].component.params.get_seeds("seeds"), (std::vector<int64_t>{10, 11, 12, 13, 14}));
  EXPECT_EQ(spec.stages[0].outputs, std::vector<std::string>{"policy"});
}

// The resolved spec is itself a valid spec that resolves to the same text.
TEST(Spec, ResolvedYamlParsesBackToTheSameText) {
  il::PluginRegistry reg({plugin_dir()});
  auto spec = parse_spec(kGood, "spec.yaml", {}, reg);
  auto again = parse_spec(spec.resolved_yaml, "resolved.yaml", {}, reg);
  EXPECT_EQ(again.resolved_yaml, spec.resolved_yaml);
}

TEST(Spec, UnknownParameterSuggestsTheClosest) {
  auto errs = errors_of(replace(kGood, "  iterations: 2", "  iteration: 2"));
  ASSERT_EQ(errs.size(), 1u);
  EXPECT_EQ(errs[0].key(), "train.iteration");
  EXPECT_EQ(errs[0].loc().file, "spec.yaml");
  EXPECT_EQ(errs[0].loc().line, 9);
  EXPECT_EQ(errs[0].loc().column, 3);
  EXPECT_NE(std::string(errs[0].what()).find("did you mean 'iterations'"), std::string::npos) << errs[0].what();
  EXPECT_NE(std::string(errs[0].what()).find("spec.yaml:9:3"), std::string::npos) << errs[0].what();
}

TEST(Spec, WrongTypeIsAnErrorNamingTheKeyTheExpectedTypeAndTheValue) {
  auto errs = errors_of(replace(kGood, "iterations: 2", "iterations: lots"));
  ASSERT_EQ(errs.size(), 1u);
  EXPECT_EQ(errs[0].key(), "train.iterations");
  EXPECT_EQ(errs[0].loc().line, 9);
  EXPECT_NE(errs[0].message().find("expected an integer"), std::string::npos) << errs[0].what();
  EXPECT_NE(errs[0].message().find("'lots'"), std::string::npos);
}

// A float where an int is expected is a type error too, not a silent truncation.
TEST(Spec, FloatForAnIntegerParameterIsATypeError) {
  auto errs = errors_of(replace(kGood, "iterations: 2", "iterations: 2.5"));
  ASSERT_EQ(errs.size(), 1u);
  EXPECT_NE(errs[0].message().find("expected an integer"), std::string::npos);
}

TEST(Spec, OutOfRangeValueIsAnErrorNamingTheAllowedRange) {
  auto errs = errors_of(replace(kGood, "max_steps: 50", "max_steps: 0"));
  ASSERT_EQ(errs.size(), 1u);
  EXPECT_EQ(errs[0].key(), "env.max_steps");
  EXPECT_EQ(errs[0].loc().line, 5);
  EXPECT_NE(errs[0].message().find("in [1, 100000]"), std::string::npos) << errs[0].what();
}

TEST(Spec, MissingRequiredValueIsAnErrorNamingTheKey) {
  auto errs = errors_of(replace(kGood, "experiment: demo\n", ""));
  ASSERT_EQ(errs.size(), 1u);
  EXPECT_EQ(errs[0].key(), "experiment");
}

// A plugin's cross-parameter rule: the evaluator needs a policy or a checkpoint.
TEST(Spec, EvaluatorWithoutPolicyOrCheckpointIsAnErrorAtItsSection) {
  auto errs = errors_of(replace(kGood, "  checkpoint: \"@train/policy\"\n", ""));
  ASSERT_EQ(errs.size(), 1u);
  EXPECT_EQ(errs[0].key(), "evaluate");
  EXPECT_EQ(errs[0].loc().line, 11);
  EXPECT_NE(errs[0].message().find("exactly one of 'policy'"), std::string::npos) << errs[0].what();
}

TEST(Spec, UnknownPluginSuggestsTheClosest) {
  auto errs = errors_of(replace(kGood, "plugin: cem", "plugin: cme"));
  ASSERT_EQ(errs.size(), 1u);
  EXPECT_EQ(errs[0].key(), "train.plugin");
  EXPECT_EQ(errs[0].loc().line, 8);
  EXPECT_NE(errs[0].message().find("did you mean 'cem'"), std::string::npos) << errs[0].what();
}

TEST(Spec, PluginOfTheWrongKindIsAnErrorNamingBothKinds) {
  auto errs = errors_of(replace(kGood, "plugin: point_mass", "plugin: reach_controller"));
  ASSERT_FALSE(errs.empty());
  EXPECT_EQ(errs[0].key(), "env.plugin");
  EXPECT_NE(errs[0].message().find("is a policy, expected a environment"), std::string::npos) << errs[0].what();
}

TEST(Spec, MalformedYamlNamesThePosition) {
  auto errs = errors_of("experiment: x\nstages: [a, b\n");
  ASSERT_EQ(errs.size(), 1u);
  EXPECT_NE(errs[0].message().find("malformed YAML"), std::string::npos);
  EXPECT_GT(errs[0].loc().line, 0);
}

TEST(Spec, UnknownTopLevelKeySuggestsTheClosest) {
  auto errs = errors_of(std::string(kGood) + "evalute: {plugin: evaluator}\n");
  ASSERT_EQ(errs.size(), 1u);
  EXPECT_EQ(errs[0].key(), "evalute");
  EXPECT_NE(errs[0].message().find("did you mean 'evaluate'"), std::string::npos) << errs[0].what();
}

// `compare:` declares the roles of a comparison (docs/report.md): kept in order, resolved back.
TEST(Spec, CompareDeclaresRolesOfStagesInOrder) {
  il::PluginRegistry reg({plugin_dir()});
  auto spec = parse_spec(std::string(kGood) + "compare: {trained: evaluate, baseline: train}\n", "spec.yaml", {}, reg);
  EXPECT_EQ(spec.compare,
            (std::vector<std::pair<std::string, std::string>>{{"trained", "evaluate"}, {"baseline", "train"}}));
  EXPECT_NE(spec.resolved_yaml.find("compare: {trained: evaluate, baseline: train}"), std::string::npos)
      << spec.resolved_yaml;
  EXPECT_EQ(parse_spec(spec.resolved_yaml, "resolved.yaml", {}, reg).resolved_yaml, spec.resolved_yaml);
  // Without it the resolved text has no compare key (older runs' spec.yaml resolve unchanged).
  EXPECT_EQ(parse_spec(kGood, "spec.yaml", {}, reg).resolved_yaml.find("compare"), std::string::npos);
}

TEST(Spec, CompareOfAnUnknownStageOrNotAMapIsAnErrorAtItsValue) {
  auto errs = errors_of(std::string(kGood) + "compare: {trained: evalute}\n");
  ASSERT_EQ(errs.size(), 1u);
  EXPECT_EQ(errs[0].key(), "compare.trained");
  EXPECT_NE(errs[0].message().find("did you mean 'evaluate'"), std::string::npos) << errs[0].what();
  EXPECT_EQ(errs[0].loc().line, 14);
  errs = errors_of(std::string(kGood) + "compare: [evaluate]\n");
  ASSERT_EQ(errs.size(), 1u);
  EXPECT_NE(errs[0].message().find("expected a map {role: stage, ...}"), std::string::npos) << errs[0].what();
  errs = errors_of(std::string(kGood) + "compare: {a: evaluate, b: evaluate}\n");
  ASSERT_EQ(errs.size(), 1u);
  EXPECT_NE(errs[0].message().find("already has the role 'a'"), std::string::npos) << errs[0].what();
}

TEST(Spec, StageWithoutASectionIsAnError) {
  auto errs = errors_of(replace(kGood, "stages: [train, evaluate]", "stages: [train, evaluate, report]"));
  ASSERT_EQ(errs.size(), 1u);
  EXPECT_NE(errs[0].message().find("has no section"), std::string::npos);
}

TEST(Spec, MisspelledArtifactReferenceSuggestsTheClosestOutput) {
  auto errs = errors_of(replace(kGood, "@train/policy", "@train/polcy"));
  ASSERT_EQ(errs.size(), 1u);
  EXPECT_EQ(errs[0].key(), "evaluate.checkpoint");
  EXPECT_NE(errs[0].message().find("did you mean 'policy'"), std::string::npos) << errs[0].what();
}

TEST(Spec, ArtifactOfAStageThatRunsLaterIsAnError) {
  auto errs = errors_of(replace(kGood, "stages: [train, evaluate]", "stages: [evaluate, train]"));
  ASSERT_EQ(errs.size(), 1u);
  EXPECT_NE(errs[0].message().find("runs later"), std::string::npos) << errs[0].what();
}

TEST(Spec, CheckpointPathThatDoesNotExistIsAnError) {
  auto errs = errors_of(replace(kGood, "@train/policy", "/no/such/checkpoint"));
  ASSERT_EQ(errs.size(), 1u);
  EXPECT_NE(errs[0].message().find("does not exist"), std::string::npos);
}

TEST(Spec, SeveralErrorsAreReportedTogether) {
  std::string s = replace(replace(kGood, "iterations: 2", "iterations: -1"), "max_steps: 50", "max_step: 50");
  auto errs = errors_of(s);
  EXPECT_EQ(errs.size(), 2u);
}

TEST(Spec, DottedOverridesSetTopLevelAndNestedValues) {
  il::PluginRegistry reg({plugin_dir()});
  auto spec = parse_spec(kGood, "spec.yaml", {"seed=11", "env.max_steps=20"}, reg);
  EXPECT_EQ(spec.seed, 11);
  EXPECT_EQ(spec.env->params.get_int("max_steps"), 20);
}

TEST(Spec, RemovalOverrideRestoresTheDefault) {
  il::PluginRegistry reg({plugin_dir()});
  auto spec = parse_spec(kGood, "spec.yaml", {"train.iterations=7", "~train.iterations"}, reg);
  EXPECT_EQ(spec.stages[0].component.params.get_int("iterations"), 20);  // deleted -> default
}

TEST(Spec, OverridesSetANestedComponentAndAListValue) {
  il::PluginRegistry reg({plugin_dir()});
  auto spec = parse_spec(kGood, "spec.yaml", {"train.policy.plugin=linear", "evaluate.seeds=[1,2,3]"}, reg);
  EXPECT_EQ(spec.stages[1].component.params.get_seeds("seeds"), (std::vector<int64_t>{1, 2, 3}));
}

TEST(Spec, OverrideWithABadValueIsAnErrorNamingTheOverride) {
  auto errs = errors_of(kGood, {"train.iterations=many"});
  ASSERT_EQ(errs.size(), 1u);
  EXPECT_EQ(errs[0].key(), "train.iterations");
  EXPECT_NE(std::string(errs[0].what()).find("command line override 'train.iterations=many'"), std::string::npos)
      << errs[0].what();
}

TEST(Spec, OverrideOfAnUnknownKeySuggestsTheClosest) {
  auto errs = errors_of(kGood, {"train.iteratons=3"});
  ASSERT_EQ(errs.size(), 1u);
  EXPECT_NE(errs[0].message().find("did you mean 'iterations'"), std::string::npos);
}

TEST(Override, KeyValueSplitsIntoTheDottedPathAndTheValue) {
  auto o = il::parse_override("bc.epochs=5");
  EXPECT_EQ(o.path, (std::vector<std::string>{"bc", "epochs"}));
  EXPECT_EQ(o.value, "5");
  EXPECT_FALSE(o.remove);
  EXPECT_EQ(il::parse_override("seed=3").path, std::vector<std::string>{"seed"});
}

TEST(Override, TildePrefixRemovesTheKey) {
  auto r = il::parse_override("~bc.early_stopping");
  EXPECT_TRUE(r.remove);
  EXPECT_EQ(r.path, (std::vector<std::string>{"bc", "early_stopping"}));
}

TEST(Override, PlusPrefixIsNotPartOfThePath) {
  EXPECT_EQ(il::parse_override("+x.y=[1, 2]").path, (std::vector<std::string>{"x", "y"}));
}

TEST(Override, ValueKeepsEqualsSignsAfterTheFirst) { EXPECT_EQ(il::parse_override("a.b=c=d").value, "c=d"); }

TEST(Override, MissingEqualsEmptyKeyOrEmptyPathPartIsAnError) {
  EXPECT_THROW(il::parse_override("noequals"), il::Error);
  EXPECT_THROW(il::parse_override("=5"), il::Error);
  EXPECT_THROW(il::parse_override("a..b=5"), il::Error);
}

TEST(Seeds, RangeIsHalfOpen) { EXPECT_EQ(il::parse_seeds("3:6"), (std::vector<int64_t>{3, 4, 5})); }

TEST(Seeds, SingleNumberIsOneSeed) { EXPECT_EQ(il::parse_seeds("7"), std::vector<int64_t>{7}); }

TEST(Seeds, EmptyNonNumericOrNegativeRangeIsAnError) {
  EXPECT_THROW(il::parse_seeds("6:3"), il::Error);
  EXPECT_THROW(il::parse_seeds("a:b"), il::Error);
  EXPECT_THROW(il::parse_seeds("-1:3"), il::Error);
}

// One declaration per option (il::declare_fields / il::read_fields): the schema takes the names,
// defaults, docs and ranges from the struct's list, and reading fills every member back.
struct FieldsProbe {
  bool flag = true;
  int64_t count = 7;
  double rate = 0.25;
  std::string mode = "a";
  std::vector<int64_t> sizes{1, 2};
  std::vector<double> weights{0.5};
  std::vector<std::string> names{"x"};
  template <class F>
  void fields(F& f) {
    f("flag", flag, "a flag");
    f("count", count, "a count").range(1, 10);
    f("rate", rate, "a rate").range(0, 1);
    f("mode", mode, "a mode").choices({"a", "b"});
    f("sizes", sizes, "sizes").min(1);
    f("weights", weights, "weights");
    f("names", names, "names");
  }
};

TEST(Params, FieldsDeclareTheSchemaAndReadTheValuesBack) {
  il::Schema s;
  il::declare_fields<FieldsProbe>(s);
  ASSERT_EQ(s.names(), (std::vector<std::string>{"flag", "count", "rate", "mode", "sizes", "weights", "names"}));
  const il::ParamDef* count = s.find("count");
  EXPECT_EQ(count->type, il::ParamType::Int);
  EXPECT_EQ(std::get<int64_t>(count->default_value), 7);
  EXPECT_EQ(count->doc, "a count");
  EXPECT_EQ(*count->min, 1);
  EXPECT_EQ(*count->max, 10);
  EXPECT_EQ(s.find("mode")->choices, (std::vector<std::string>{"a", "b"}));
  EXPECT_EQ(s.find("sizes")->type, il::ParamType::IntList);
  EXPECT_EQ(s.find("weights")->type, il::ParamType::FloatList);
  EXPECT_EQ(s.find("names")->type, il::ParamType::StringList);

  il::Params p;
  p.set("flag", false);
  p.set("count", int64_t{3});
  p.set("rate", 0.75);
  p.set("mode", std::string("b"));
  p.set("sizes", std::vector<int64_t>{4});
  p.set("weights", std::vector<double>{1.5, 2.5});
  p.set("names", std::vector<std::string>{"y", "z"});
  const auto v = il::read_fields<FieldsProbe>(p);
  EXPECT_FALSE(v.flag);
  EXPECT_EQ(v.count, 3);
  EXPECT_EQ(v.rate, 0.75);
  EXPECT_EQ(v.mode, "b");
  EXPECT_EQ(v.sizes, (std::vector<int64_t>{4}));
  EXPECT_EQ(v.weights, (std::vector<double>{1.5, 2.5}));
  EXPECT_EQ(v.names, (std::vector<std::string>{"y", "z"}));
  // A value of another type than declared is the plugin's bug, reported by name.
  p.set("count", 1.5);
  EXPECT_THROW(il::read_fields<FieldsProbe>(p), il::Error);
}
