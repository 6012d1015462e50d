// Composed specs (`include:`): the merge rule (mappings merge, anything else replaces, null
// removes, the including file wins, command-line overrides last), relative paths, errors that
// name the file holding the value, and the include errors (missing, cycle, depth, not a mapping).
#include <gtest/gtest.h>

#include "il/spec.h"
#include "il_test/support.h"

namespace fs = std::filesystem;
using namespace il::test;

namespace {

const char* kBase = R"(experiment: demo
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

il::ExperimentSpec load(const fs::path& f, const std::vector<std::string>& overrides = {}) {
  il::PluginRegistry reg({plugin_dir()});
  return il::load_spec(f, overrides, reg);
}

std::vector<il::SpecError> errors_of(const fs::path& f) {
  il::PluginRegistry reg({plugin_dir()});
  try {
    il::load_spec(f, {}, reg);
  } catch (const il::SpecErrors& e) {
    return e.errors();
  }
  ADD_FAILURE() << f << " was accepted";
  return {};
}

// The base spec with command-line overrides: what a composed spec must resolve to.
std::string base_with(const TempDir& d, const std::vector<std::string>& overrides) {
  write_text(d / "plain.yaml", kBase);
  return load(d / "plain.yaml", overrides).resolved_yaml;
}

bool has(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

}  // namespace

TEST(SpecInclude, IncludedKeysAreMergedUnderTheFilesOwnKeys) {
  TempDir d;
  write_text(d / "base.yaml", kBase);
  write_text(d / "child.yaml", "include: base.yaml\nexperiment: child\ntrain: {iterations: 5}\nenv: {max_steps: 20}\n");
  auto spec = load(d / "child.yaml");
  EXPECT_EQ(spec.resolved_yaml, base_with(d, {"experiment=child", "train.iterations=5", "env.max_steps=20"}));
  EXPECT_EQ(spec.includes, std::vector<std::string>{(d / "base.yaml").string()});
}

TEST(SpecInclude, ListsReplaceAndNullRemovesAnIncludedKey) {
  TempDir d;
  write_text(d / "base.yaml", kBase);
  write_text(d / "child.yaml", "include: base.yaml\nstages: [train]\nevaluate: null\ntrain: {iterations: ~}\n");
  EXPECT_EQ(load(d / "child.yaml").resolved_yaml, base_with(d, {"stages=[train]", "~evaluate", "~train.iterations"}));
}

TEST(SpecInclude, AListOfIncludesMergesInOrderAndTheOwnKeysWin) {
  TempDir d;
  write_text(d / "base.yaml", kBase);
  write_text(d / "a.yaml", "seed: 7\ntrain: {iterations: 3, population: 6}\n");
  write_text(d / "b.yaml", "train: {iterations: 4}\n");
  write_text(d / "child.yaml", "include: [base.yaml, a.yaml, b.yaml]\nseed: 8\n");
  EXPECT_EQ(load(d / "child.yaml").resolved_yaml, base_with(d, {"seed=8", "train.iterations=4", "train.population=6"}));
}

// Three levels deep (section -> component -> key), from the including file and from a later include:
// the merge copies two mappings on the way, and each copy must stay owned by the merged spec
// (yaml-cpp's node memory; spec_compose.cpp's KeepAlive). This once read freed memory: a crash,
// or the component replaced by the name of another key.
TEST(SpecInclude, AKeyThreeLevelsDownMergesIntoAnIncludedComponent) {
  TempDir d;
  const char* base = R"(experiment: demo
env: {plugin: point_mass, max_steps: 50}
stages: [evaluate]
evaluate:
  plugin: evaluator
  policy: {plugin: reach_controller}
  seeds: "10:15"
)";
  write_text(d / "plain.yaml", base);
  const std::string want = load(d / "plain.yaml", {"evaluate.policy.kp=2.5"}).resolved_yaml;
  ASSERT_TRUE(has(want, "kp: 2.5"));
  write_text(d / "base.yaml", base);
  write_text(d / "child.yaml", "include: base.yaml\nevaluate: {policy: {kp: 2.5}}\n");
  write_text(d / "part.yaml", "evaluate:\n  policy:\n    kp: 2.5\n");
  write_text(d / "both.yaml", "include: [base.yaml, part.yaml]\n");
  for (int i = 0; i < 3; ++i) {  // again: freed memory may be reused by the next load
    EXPECT_EQ(load(d / "child.yaml").resolved_yaml, want);
    EXPECT_EQ(load(d / "both.yaml").resolved_yaml, want);
  }
}

TEST(SpecInclude, CommandLineOverridesApplyAfterTheIncludes) {
  TempDir d;
  write_text(d / "base.yaml", kBase);
  write_text(d / "child.yaml", "include: base.yaml\ntrain: {iterations: 5}\n");
  EXPECT_EQ(load(d / "child.yaml", {"train.iterations=9"}).resolved_yaml, base_with(d, {"train.iterations=9"}));
}

TEST(SpecInclude, AStageSectionCanIncludeAFileRelativeToTheIncludingFilesFolder) {
  TempDir d;
  write_text(d / "specs/parts/cem.yaml", "include: more.yaml\nplugin: cem\niterations: 6\n");
  write_text(d / "specs/parts/more.yaml", "population: 6\n");  // relative to parts/, not to specs/
  std::string child = kBase;
  child.replace(child.find("train:\n  plugin: cem\n  iterations: 2\n"), 37,
                "train: {include: parts/cem.yaml, episodes: 1}\n");
  write_text(d / "specs/child.yaml", child);
  auto spec = load(d / "specs/child.yaml");
  EXPECT_EQ(spec.resolved_yaml, base_with(d, {"train.iterations=6", "train.population=6", "train.episodes=1"}));
  EXPECT_EQ(spec.includes.size(), 2u);
}

TEST(SpecInclude, ABadValueInAnIncludedFileIsReportedAtThatFilesLineAndColumn) {
  TempDir d;
  write_text(d / "base.yaml",
             std::string(kBase).replace(std::string(kBase).find("iterations: 2"), 13, "iterations: many"));
  write_text(d / "child.yaml", "# a comment\ninclude: base.yaml\nexperiment: child\n");
  auto errs = errors_of(d / "child.yaml");
  ASSERT_EQ(errs.size(), 1u);
  EXPECT_EQ(errs[0].key(), "train.iterations");
  EXPECT_EQ(errs[0].loc().file, (d / "base.yaml").string());
  EXPECT_EQ(errs[0].loc().line, 9);
  EXPECT_EQ(errs[0].loc().column, 15);
}

TEST(SpecInclude, ABadValueInTheIncludingFileIsReportedThere) {
  TempDir d;
  write_text(d / "base.yaml", kBase);
  write_text(d / "child.yaml", "include: base.yaml\ntrain:\n  itrations: 5\n");
  auto errs = errors_of(d / "child.yaml");
  ASSERT_EQ(errs.size(), 1u);
  EXPECT_EQ(errs[0].key(), "train.itrations");
  EXPECT_EQ(errs[0].loc().file, (d / "child.yaml").string());
  EXPECT_EQ(errs[0].loc().line, 3);
  EXPECT_TRUE(has(errs[0].message(), "did you mean 'iterations'")) << errs[0].what();
}

TEST(SpecInclude, AnErrorAtAMergedSectionKeepsThePositionOfTheSection) {
  TempDir d;
  write_text(d / "base.yaml", kBase);
  write_text(d / "child.yaml", "include: base.yaml\nevaluate: {checkpoint: null}\n");  // neither policy nor checkpoint
  auto errs = errors_of(d / "child.yaml");
  ASSERT_EQ(errs.size(), 1u);
  EXPECT_EQ(errs[0].key(), "evaluate");
  EXPECT_EQ(errs[0].loc().file, (d / "base.yaml").string());
  EXPECT_EQ(errs[0].loc().line, 11);
}

TEST(SpecInclude, AMissingIncludeNamesTheFileAndTheKey) {
  TempDir d;
  write_text(d / "child.yaml", "experiment: child\ntrain:\n  include: [cem.yaml, nope.yaml]\n");
  write_text(d / "cem.yaml", "plugin: cem\n");
  auto errs = errors_of(d / "child.yaml");
  ASSERT_FALSE(errs.empty());
  EXPECT_EQ(errs[0].key(), "train.include[1]");
  EXPECT_EQ(errs[0].loc().file, (d / "child.yaml").string());
  EXPECT_EQ(errs[0].loc().line, 3);
  EXPECT_TRUE(has(errs[0].message(), "cannot include 'nope.yaml'") && has(errs[0].message(), "nope.yaml"))
      << errs[0].what();
}

TEST(SpecInclude, AnIncludeCycleIsAnErrorNamingTheFiles) {
  TempDir d;
  write_text(d / "a.yaml", "include: b.yaml\n");
  write_text(d / "b.yaml", "include: a.yaml\n");
  auto errs = errors_of(d / "a.yaml");
  ASSERT_EQ(errs.size(), 1u);
  EXPECT_EQ(errs[0].loc().file, (d / "b.yaml").string());
  EXPECT_TRUE(has(errs[0].message(), "include cycle: " + (d / "a.yaml").string() + " -> " + (d / "b.yaml").string() +
                                         " -> " + (d / "a.yaml").string()))
      << errs[0].what();
}

TEST(SpecInclude, AFileIncludingItselfIsACycle) {
  TempDir d;
  write_text(d / "a.yaml", "include: ./a.yaml\n");
  auto errs = errors_of(d / "a.yaml");
  ASSERT_EQ(errs.size(), 1u);
  EXPECT_TRUE(has(errs[0].message(), "include cycle")) << errs[0].what();
}

TEST(SpecInclude, IncludesNestedTooDeepAreAnError) {
  TempDir d;
  for (int i = 0; i < 20; ++i)
    write_text(d / ("f" + std::to_string(i) + ".yaml"), "include: f" + std::to_string(i + 1) + ".yaml\n");
  write_text(d / "f20.yaml", kBase);
  auto errs = errors_of(d / "f0.yaml");
  ASSERT_EQ(errs.size(), 1u);
  EXPECT_TRUE(has(errs[0].message(), "nest deeper than 16 files")) << errs[0].what();
  EXPECT_EQ(errs[0].loc().file, (d / "f16.yaml").string());
  // 16 levels are fine
  EXPECT_NO_THROW(load(d / "f4.yaml"));
}

TEST(SpecInclude, TheSameFileIncludedTooOftenIsAnError) {
  TempDir d;
  write_text(d / "part.yaml", "seed: 1\n");
  std::string many = "include: [";
  for (int i = 0; i < 70; ++i) many += std::string(i ? ", " : "") + "part.yaml";
  write_text(d / "a.yaml", many + "]\n");
  auto errs = errors_of(d / "a.yaml");
  ASSERT_FALSE(errs.empty());
  EXPECT_TRUE(has(errs[0].message(), "at most 64 files")) << errs[0].what();
}

TEST(SpecInclude, AnIncludedFileMustHoldAMappingAndIncludeMustNameFiles) {
  TempDir d;
  write_text(d / "list.yaml", "[1, 2]\n");
  write_text(d / "a.yaml", "include: list.yaml\n");
  auto errs = errors_of(d / "a.yaml");
  ASSERT_EQ(errs.size(), 1u);
  EXPECT_EQ(errs[0].loc().file, (d / "list.yaml").string());
  EXPECT_TRUE(has(errs[0].message(), "must hold a mapping")) << errs[0].what();

  write_text(d / "b.yaml", "include: {file: list.yaml}\n");
  errs = errors_of(d / "b.yaml");
  ASSERT_EQ(errs.size(), 1u);
  EXPECT_EQ(errs[0].key(), "include");
  EXPECT_EQ(errs[0].loc().line, 1);

  write_text(d / "c.yaml", "include: [[x.yaml]]\n");
  errs = errors_of(d / "c.yaml");
  ASSERT_EQ(errs.size(), 1u);
  EXPECT_EQ(errs[0].key(), "include[0]");
}

TEST(SpecInclude, MalformedYamlAndDuplicateKeysInAnIncludedFileNameThatFile) {
  TempDir d;
  write_text(d / "bad.yaml", "seed: [1\n");
  write_text(d / "dup.yaml", "seed: 1\nseed: 2\n");
  write_text(d / "a.yaml", "include: bad.yaml\n");
  write_text(d / "b.yaml", "include: dup.yaml\n");
  auto errs = errors_of(d / "a.yaml");
  ASSERT_EQ(errs.size(), 1u);
  EXPECT_EQ(errs[0].loc().file, (d / "bad.yaml").string());
  EXPECT_TRUE(has(errs[0].message(), "malformed YAML")) << errs[0].what();
  errs = errors_of(d / "b.yaml");
  ASSERT_EQ(errs.size(), 1u);
  EXPECT_EQ(errs[0].loc().file, (d / "dup.yaml").string());
  EXPECT_EQ(errs[0].loc().line, 2);
}

TEST(SpecInclude, MergingIntoAnAliasedMappingDoesNotChangeItsOtherUses) {
  TempDir d;
  std::string base = kBase;
  base.replace(base.find("train:\n  plugin: cem\n  iterations: 2\n"), 37,
               "train: &t {plugin: cem, iterations: 2}\nspare: *t\n");
  base.replace(base.find("stages: [train, evaluate]"), 25, "stages: [train, spare, evaluate]");
  write_text(d / "base.yaml", base);
  write_text(d / "child.yaml", "include: base.yaml\ntrain: {iterations: 5}\n");
  auto spec = load(d / "child.yaml");
  EXPECT_EQ(spec.stage("train")->component.params.get_int("iterations"), 5);
  EXPECT_EQ(spec.stage("spare")->component.params.get_int("iterations"), 2);
}

TEST(SpecInclude, TheResolvedSpecOfAComposedSpecResolvesToItself) {
  TempDir d;
  write_text(d / "base.yaml", kBase);
  write_text(d / "child.yaml", "include: base.yaml\ntrain: {iterations: 5}\n");
  auto spec = load(d / "child.yaml");
  write_text(d / "run_spec.yaml", spec.resolved_yaml);
  EXPECT_EQ(load(d / "run_spec.yaml").resolved_yaml, spec.resolved_yaml);
}
