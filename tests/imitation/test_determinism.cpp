// Reproducibility: the same spec, seed and thread count give bit-identical metrics.jsonl values
// and summary.json numbers (wall times and rates excluded) for PPO, CEM, collect, BC and DAgger,
// on point_mass and on a small CarRacing study; another seed gives other numbers.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "il/files.h"
#include "il_test/support.h"
#include "run_numbers.h"

namespace fs = std::filesystem;
using nlohmann::json;

using namespace il::test;

namespace {

const char* kPointMassStudy = R"(experiment: determinism_pm
seed: 4
threads: 2
env: {plugin: point_mass, max_steps: 40}
stages: [ppo, eval_ppo, cem, demos, bc, eval_bc, dagger, eval_dagger]
ppo:
  plugin: ppo
  policy: {plugin: mlp_actor_critic}
  total_timesteps: 2048
  n_envs: 4
  n_steps: 128
  batch_size: 128
  n_epochs: 2
eval_ppo: {plugin: evaluator, checkpoint: "@ppo/policy", seeds: "1000:1004"}
cem: {plugin: cem, policy: {plugin: linear}, iterations: 3, population: 8, episodes: 1}
demos: {plugin: collect, policy: {plugin: reach_controller}, seeds: "0:4"}
bc: {plugin: bc, dataset: "@demos/dataset", policy: {plugin: mlp, layers: [16]}, epochs: 3}
eval_bc: {plugin: evaluator, checkpoint: "@bc/policy", seeds: "1000:1004"}
dagger:
  plugin: dagger
  dataset: "@demos/dataset"
  policy: {plugin: mlp, layers: [16]}
  expert: {plugin: reach_controller}
  rounds: 2
  episodes_per_round: 2
  seeds: "100:104"
  bc_epochs: 2
  epochs: 2
  eval_seeds: "1000:1002"
  shift_seeds: "2000:2002"
  reserve_episode_steps: 40
eval_dagger: {plugin: evaluator, checkpoint: "@dagger/policy", seeds: "1000:1004"}
)";

TEST(Determinism, PointMassStudyWithTheSameSeedGivesBitIdenticalMetricsAndSummary) {
  il::test::TempDir d("il_determinism");
  const RunNumbers a = run_spec(d, kPointMassStudy, "a"), b = run_spec(d, kPointMassStudy, "b");
  expect_identical(a, b);
  // Not vacuous: the untrained policies' initial weights and every stream follow the seed.
  const RunNumbers c = run_spec(d, kPointMassStudy, "c", "seed=5");
  EXPECT_NE(a.summary, c.summary);
}

const char* kCarRacingStudy = R"(experiment: determinism_cr
seed: 0
threads: 2
env: {plugin: car_racing, max_episode_steps: 25}
stages: [demos, bc, eval_bc, dagger, eval_dagger]
demos: {plugin: collect, policy: {plugin: car_racing_pilot}, seeds: "0:2"}
bc: {plugin: bc, dataset: "@demos/dataset", policy: {plugin: cnn}, epochs: 1, val_fraction: 0.5}
eval_bc: {plugin: evaluator, checkpoint: "@bc/policy", seeds: "1000000:1000002"}
dagger:
  plugin: dagger
  dataset: "@demos/dataset"
  checkpoint: "@bc/policy"
  expert: {plugin: car_racing_pilot}
  val_fraction: 0.5
  rounds: 1
  episodes_per_round: 1
  epochs: 1
  eval_seeds: "1000000:1000001"
  shift_seeds: "3000000:3000001"
  evaluate_initial: false
  reserve_episode_steps: 25
eval_dagger: {plugin: evaluator, checkpoint: "@dagger/policy", seeds: "1000000:1000002"}
)";

TEST(Determinism, CarRacingStudyWithTheSameSeedGivesBitIdenticalMetricsAndSummary) {
  il::test::TempDir d("il_determinism");
  expect_identical(run_spec(d, kCarRacingStudy, "a"), run_spec(d, kCarRacingStudy, "b"));
}

}  // namespace
