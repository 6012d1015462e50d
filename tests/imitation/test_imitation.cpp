// Imitation-learning tests (one torch executable): BC reduces its loss, the split is by episode,
// beta schedules, DAgger labels every state with the expert's action and aggregates the right
// counts (point_mass + reach_controller expert + mlp learner, through the runner), and the
// end-to-end mini study (configs/dagger_mini.yaml on car_racing) produces every output.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <numeric>

#include "il/checkpoint.h"
#include "il/dataset.h"
#include "il/files.h"
#include "il/imitation.h"
#include "il/metrics.h"
#include "il/registry.h"
#include "il/spec.h"
#include "il/stage.h"
#include "il_test/support.h"

namespace fs = std::filesystem;
namespace im = il::imitation;
using nlohmann::json;

namespace {

using il::test::registry;
using il::test::run_command;
using il::test::TempDir;

json read_json(const fs::path& p) { return json::parse(il::read_file(p)); }

// The only run directory under results/<experiment>/.
fs::path run_dir_of(const fs::path& results, const std::string& experiment) {
  fs::path found;
  for (const auto& e : fs::directory_iterator(results / experiment))
    if (e.is_directory()) found = e.path();
  return found;
}

// Writes `spec` into d, runs it with the build's runner and returns the run directory of
// `experiment`; "" with a test failure when the run fails.
fs::path run_spec(const TempDir& d, const std::string& spec, const std::string& experiment) {
  { std::ofstream(d.path / "spec.yaml") << spec; }
  auto [rc, out] = run_command(il::test::runner() + " " + (d.path / "spec.yaml").string() +
                               " results_dir=" + (d.path / "results").string());
  if (rc != 0) {
    ADD_FAILURE() << out;
    return {};
  }
  return run_dir_of(d.path / "results", experiment);
}

std::shared_ptr<il::Policy> make(il::PluginRegistry& reg, const std::string& yaml, const il::ObservationSpace& obs,
                                 const il::ActionSpace& act) {
  auto spec = il::component_from_yaml(yaml, il::PluginKind::Policy, "test", reg);
  il::CreateContext c{&obs, &act};
  return reg.create_as<il::Policy>(spec, c);
}

il::ObservationSpace state_space(int64_t n) {
  il::ObservationSpace s;
  s.parts.push_back({"state", il::Box{{n}, il::DType::Float32, {-4.0f}, {4.0f}}});
  return s;
}
il::ActionSpace box_actions(int64_t n) {
  il::ActionSpace a;
  a.box = il::Box{{n}, il::DType::Float32, {-1.0f}, {1.0f}};
  return a;
}

const im::EpisodeRows kFiveEpisodes = {{0, 3}, {3, 5}, {5, 9}, {9, 10}, {10, 14}};

// A tiny dataset: 12 "episodes" of 40 states, labels a clipped linear controller; a quarter of the
// episodes held out. Seeds torch's global generator with 0 (the states come from their own).
struct BcData {
  il::ObservationSpace obs_space = state_space(6);
  il::ActionSpace act_space = box_actions(2);
  il::Transitions t{obs_space, {"state"}, 2};
  im::EpisodeRows eps;
  im::Split split;
  torch::Tensor obs, labels;  // views of t

  BcData() {
    torch::manual_seed(0);
    il::ObservationBatch b(obs_space, 1);
    auto gen = at::make_generator<at::CPUGeneratorImpl>(7);
    for (int e = 0; e < 12; ++e) {
      int64_t begin = t.size();
      for (int k = 0; k < 40; ++k) {
        auto x = torch::randn({6}, gen);
        std::memcpy(b.part<float>("state"), x.data_ptr<float>(), 6 * sizeof(float));
        float a[2] = {std::clamp(0.8f * x[0].item<float>() - 0.5f * x[2].item<float>(), -1.0f, 1.0f),
                      std::clamp(0.6f * x[1].item<float>() - 0.4f * x[3].item<float>(), -1.0f, 1.0f)};
        t.add(b.at(0), a);
      }
      eps.emplace_back(begin, t.size());
    }
    split = im::split_by_episode(eps, 0.25);
    obs = im::obs_tensor(t, "state");
    labels = im::label_tensor(t);
  }
  BcData(const BcData&) = delete;  // obs and labels view t
  BcData& operator=(const BcData&) = delete;
};

// A point_mass env factory with an untrained mlp learner and the reach_controller expert
// (constructed after configure_torch).
struct Mixture {
  il::EnvFactory envs{registry(), il::component_from_yaml("{plugin: point_mass, max_steps: 20}", il::PluginKind::Env,
                                                          "test", registry())};
  std::shared_ptr<il::Policy> learner =
      make(registry(), "{plugin: mlp, layers: [4]}", envs.observation_space(), envs.action_space());
  std::shared_ptr<il::Policy> expert =
      make(registry(), "{plugin: reach_controller}", envs.observation_space(), envs.action_space());
};

}  // namespace

TEST(Imitation, BetaScheduleParsesKnownNamesAndRejectsOthers) {
  EXPECT_EQ(im::parse_beta_schedule("linear"), im::BetaSchedule::Linear);
  EXPECT_THROW(im::parse_beta_schedule("cosine"), il::Error);
}

TEST(Imitation, ConstantBetaIsTheStartValueInEveryRound) {
  for (int i = 1; i <= 5; ++i) {
    EXPECT_DOUBLE_EQ(im::beta_for_round(im::BetaSchedule::Constant, i, 5, 0.0, 0.5), 0.0);
    EXPECT_DOUBLE_EQ(im::beta_for_round(im::BetaSchedule::Constant, i, 5, 0.3, 0.5), 0.3);
  }
}

TEST(Imitation, ExponentialBetaIsPToThePowerOfTheRound) {
  for (int i = 1; i <= 5; ++i)
    EXPECT_DOUBLE_EQ(im::beta_for_round(im::BetaSchedule::Exponential, i, 5, 0.0, 0.5), std::pow(0.5, i));
}

TEST(Imitation, LinearBetaDecaysFromTheStartValueToZeroAfterTheLastRound) {
  using S = im::BetaSchedule;
  EXPECT_DOUBLE_EQ(im::beta_for_round(S::Linear, 1, 5, 1.0, 0.5), 1.0);
  EXPECT_DOUBLE_EQ(im::beta_for_round(S::Linear, 2, 5, 1.0, 0.5), 0.8);
  EXPECT_DOUBLE_EQ(im::beta_for_round(S::Linear, 5, 5, 1.0, 0.5), 0.2);
  EXPECT_DOUBLE_EQ(im::beta_for_round(S::Linear, 6, 5, 1.0, 0.5), 0.0);
  EXPECT_DOUBLE_EQ(im::beta_for_round(S::Linear, 3, 4, 0.5, 0.5), 0.25);
}

TEST(Imitation, SplitHoldsOutTheLastEpisodes) {
  auto s = im::split_by_episode(kFiveEpisodes, 0.3);  // ceil(1.5) = 2 episodes held out: the last two
  EXPECT_EQ(s.val_episodes, 2);
  EXPECT_EQ(s.train_episodes, 3);
  EXPECT_EQ(s.train, (std::vector<int64_t>{0, 1, 2, 3, 4, 5, 6, 7, 8}));
  EXPECT_EQ(s.val, (std::vector<int64_t>{9, 10, 11, 12, 13}));
}

TEST(Imitation, SplitWithAZeroFractionHoldsOutNothing) {
  EXPECT_TRUE(im::split_by_episode(kFiveEpisodes, 0.0).val.empty());
}

TEST(Imitation, SplitOfOneEpisodeHoldsOutNothing) {
  auto one = im::split_by_episode({{0, 7}}, 0.5);  // one episode: nothing can be held out
  EXPECT_EQ(one.train.size(), 7u);
  EXPECT_TRUE(one.val.empty());
}

TEST(Imitation, SplitKeepsAtLeastOneTrainingEpisode) {
  EXPECT_EQ(im::split_by_episode(kFiveEpisodes, 0.9).train_episodes, 1);
}

TEST(Imitation, FirstEpisodesTakesThoseEpisodesAndTheirRows) {
  EXPECT_EQ(im::first_episodes(kFiveEpisodes, 2).size(), 2u);
  EXPECT_EQ(im::rows_of(im::first_episodes(kFiveEpisodes, 2)).size(), 5u);
}

TEST(Imitation, BcReducesItsLossAndKeepsTheBestEpochsWeights) {
  il::nn::configure_torch(1);
  il::PluginRegistry reg({il::test::plugin_dir()});
  auto obs_space = state_space(6);
  auto act_space = box_actions(2);
  auto policy = make(reg, "{plugin: mlp, layers: [32, 32]}", obs_space, act_space);
  auto* net = dynamic_cast<il::nn::ActionRegressor*>(policy.get());
  ASSERT_NE(net, nullptr);
  const BcData data;  // after the policy: its initial weights do not depend on the data's seed
  const auto& split = data.split;
  const torch::Tensor& obs = data.obs;
  const torch::Tensor& labels = data.labels;
  ASSERT_EQ(split.val.size(), 3u * 40u);
  const double before_train = im::regression_loss(*net, obs, labels, split.train);
  const double before_val = im::regression_loss(*net, obs, labels, split.val);
  im::TrainOptions o;
  o.epochs = 40;
  o.batch_size = 32;
  o.lr = 3e-3;
  o.seed = 1;
  int calls = 0;
  auto r = im::train_regressor(*net, obs, labels, split.train, split.val, o, [&](const im::EpochStats& e) {
    ++calls;
    EXPECT_EQ(e.samples, static_cast<int64_t>(split.train.size()));
    EXPECT_FALSE(std::isnan(e.val_loss));
  });
  EXPECT_EQ(calls, 40);
  EXPECT_LT(r.epochs.back().train_loss, 0.2 * before_train) << before_train;
  EXPECT_LT(r.best_val_loss, 0.3 * before_val) << before_val;
  EXPECT_GE(r.best_epoch, 1);
  // keep_best: the weights in the end are the best epoch's.
  EXPECT_NEAR(im::regression_loss(*net, obs, labels, split.val), r.best_val_loss, 1e-6);
  // The env-space imitation loss equals the network-space loss for mlp (identity to_network) up to clipping.
  EXPECT_LE(im::action_mse(*net, obs, labels, split.val), r.best_val_loss + 1e-6);
}

// Validating only after the last epoch (DAgger's rounds) trains the same weights and reports the
// same final losses as validating every epoch; the one pass's action_mse is the separate pass's
// bits, so the shift diagnostic can take it instead of running the rows again.
TEST(Imitation, BcValidatedOnlyAfterItsLastEpochEndsWithTheSameWeightsAndLosses) {
  il::nn::configure_torch(1);
  il::PluginRegistry reg({il::test::plugin_dir()});
  const BcData data;
  auto train = [&](bool every, std::vector<double>& val) {
    auto p = make(reg, "{plugin: mlp, layers: [16]}", data.obs_space, data.act_space);
    p->seed(3);
    auto* net = dynamic_cast<il::nn::ActionRegressor*>(p.get());
    im::TrainOptions o;
    o.epochs = 4, o.batch_size = 32, o.lr = 3e-3, o.seed = 2, o.keep_best = false;
    o.validate_every_epoch = every;
    auto r = im::train_regressor(*net, data.obs, data.labels, data.split.train, data.split.val, o,
                                 [&](const im::EpochStats& e) { val.push_back(e.val_loss); });
    EXPECT_EQ(r.final_val_action_mse, im::action_mse(*net, data.obs, data.labels, data.split.val));
    EXPECT_EQ(r.epochs.back().val_loss, im::regression_loss(*net, data.obs, data.labels, data.split.val));
    return std::make_pair(std::move(p), r);
  };
  std::vector<double> every_val, last_val;
  auto [pa, ra] = train(true, every_val);
  auto [pb, rb] = train(false, last_val);
  ASSERT_EQ(every_val.size(), 4u);
  ASSERT_EQ(last_val.size(), 4u);
  for (int e = 0; e < 3; ++e) {
    EXPECT_FALSE(std::isnan(every_val[e])) << e;
    EXPECT_TRUE(std::isnan(last_val[e])) << e;
  }
  EXPECT_EQ(every_val[3], last_val[3]);
  EXPECT_EQ(ra.final_val_action_mse, rb.final_val_action_mse);
  EXPECT_EQ(rb.best_epoch, 4);
  const auto wa = dynamic_cast<il::nn::ActionRegressor*>(pa.get())->module().parameters();
  const auto wb = dynamic_cast<il::nn::ActionRegressor*>(pb.get())->module().parameters();
  ASSERT_EQ(wa.size(), wb.size());
  for (std::size_t i = 0; i < wa.size(); ++i) EXPECT_TRUE(torch::equal(wa[i], wb[i])) << i;
}

// Early stopping: with patience 1 and a huge learning rate the val loss stops improving soon.
TEST(Imitation, BcStopsEarlyWhenTheValidationLossStopsImproving) {
  il::nn::configure_torch(1);
  il::PluginRegistry reg({il::test::plugin_dir()});
  const BcData data;
  auto p2 = make(reg, "{plugin: mlp, layers: [32, 32]}", data.obs_space, data.act_space);
  im::TrainOptions o;
  o.batch_size = 32;
  o.seed = 1;
  o.lr = 5.0;
  o.patience = 1;
  o.epochs = 50;
  auto r2 = im::train_regressor(*dynamic_cast<il::nn::ActionRegressor*>(p2.get()), data.obs, data.labels,
                                data.split.train, data.split.val, o);
  EXPECT_TRUE(r2.stopped_early);
  EXPECT_LT(r2.epochs.size(), 50u);
}

// Ctrl-C: training stops before the next batch and records no part epoch (the stage is re-run).
TEST(Imitation, BcStopsAtTheNextBatchAfterACtrlC) {
  il::nn::configure_torch(1);
  il::PluginRegistry reg({il::test::plugin_dir()});
  const BcData data;
  auto p = make(reg, "{plugin: mlp, layers: [8]}", data.obs_space, data.act_space);
  auto* net = dynamic_cast<il::nn::ActionRegressor*>(p.get());
  im::TrainOptions o;
  o.epochs = 5, o.batch_size = 16, o.seed = 5;
  struct Reset {
    ~Reset() { il::StageContext::set_stop_requested(false); }
  } reset;
  auto r = im::train_regressor(*net, data.obs, data.labels, data.split.train, {}, o, [](const im::EpochStats& e) {
    if (e.epoch == 2) il::StageContext::set_stop_requested(true);
  });
  EXPECT_EQ(r.epochs.size(), 2u);
  std::vector<torch::Tensor> before;
  for (const auto& t : net->module().parameters()) before.push_back(t.detach().clone());
  r = im::train_regressor(*net, data.obs, data.labels, data.split.train, {}, o);  // still requested
  EXPECT_TRUE(r.epochs.empty());
  const auto after = net->module().parameters();
  for (std::size_t i = 0; i < before.size(); ++i) EXPECT_TRUE(torch::equal(before[i], after[i])) << i;
}

// Same seed, same data: the same result (seeded shuffling).
TEST(Imitation, BcWithTheSameSeedAndDataGivesTheSameLoss) {
  il::nn::configure_torch(1);
  il::PluginRegistry reg({il::test::plugin_dir()});
  const BcData data;
  auto a1 = make(reg, "{plugin: mlp, layers: [8]}", data.obs_space, data.act_space);
  auto a2 = make(reg, "{plugin: mlp, layers: [8]}", data.obs_space, data.act_space);
  auto* n1 = dynamic_cast<il::nn::ActionRegressor*>(a1.get());
  auto* n2 = dynamic_cast<il::nn::ActionRegressor*>(a2.get());
  {
    torch::NoGradGuard ng;
    auto p1 = n1->module().parameters(), q = n2->module().parameters();
    for (std::size_t i = 0; i < p1.size(); ++i) q[i].copy_(p1[i]);
  }
  im::TrainOptions o;
  o.epochs = 2, o.batch_size = 16, o.seed = 5;
  auto ra = im::train_regressor(*n1, data.obs, data.labels, data.split.train, {}, o);
  auto rb = im::train_regressor(*n2, data.obs, data.labels, data.split.train, {}, o);
  EXPECT_DOUBLE_EQ(ra.epochs.back().train_loss, rb.epochs.back().train_loss);
}

// DAgger through the runner on point_mass: demos by reach_controller, an mlp learner, 2 rounds.
TEST(Imitation, DaggerLabelsEveryStateWithTheExpertAndAggregates) {
  TempDir d;
  const std::string spec = R"(experiment: dagger_pm
seed: 3
threads: 2
env: {plugin: point_mass, max_steps: 25}
stages: [demos, dagger]
demos:
  plugin: collect
  policy: {plugin: reach_controller}
  seeds: "0:4"
dagger:
  plugin: dagger
  dataset: "@demos/dataset"
  policy: {plugin: mlp, layers: [16]}
  expert: {plugin: reach_controller}
  rounds: 2
  episodes_per_round: 3
  seeds: "100:106"
  beta_schedule: exponential
  beta_p: 0.5
  bc_epochs: 3
  epochs: 2
  val_fraction: 0.25
  eval_seeds: "1000:1003"
  shift_seeds: "2000:2002"
  save_dataset: true
  reserve_episode_steps: 25
)";
  const fs::path run = run_spec(d, spec, "dagger_pm");
  ASSERT_FALSE(run.empty());
  il::PluginRegistry reg({il::test::plugin_dir()});
  il::Dataset demos = il::Dataset::load(run / "demos" / "dataset");
  il::Dataset agg = il::Dataset::load(run / "dagger" / "dagger_dataset");
  EXPECT_EQ(agg.episodes().size(), 6u);  // 2 rounds x 3 episodes
  std::vector<int64_t> seeds;
  for (const auto& e : agg.episodes()) seeds.push_back(e.seed);
  std::sort(seeds.begin(), seeds.end());
  EXPECT_EQ(seeds, (std::vector<int64_t>{100, 101, 102, 103, 104, 105}));

  // Every stored label is the expert's action on the stored state.
  const il::Transitions& t = agg.transitions();
  ASSERT_GT(t.size(), 0);
  auto expert = make(reg, "{plugin: reach_controller}", agg.observation_space(), agg.action_space());
  std::vector<int64_t> rows(static_cast<std::size_t>(t.size()));
  std::iota(rows.begin(), rows.end(), 0);
  il::ObservationBatch batch;
  std::vector<float> labels;
  t.gather(rows, batch, &labels);
  std::vector<float> acts(labels.size());
  expert->act(batch, acts, true);
  for (std::size_t i = 0; i < acts.size(); ++i) ASSERT_FLOAT_EQ(acts[i], labels[i]) << "row " << i / 2;

  // Counts: the aggregate is the demos plus every state visited in the rounds.
  json summary = read_json(run / "summary.json")["stages"]["dagger"];
  const int64_t n_demo = demos.transitions().size();
  EXPECT_EQ(summary["demo_transitions"].get<int64_t>(), n_demo);
  EXPECT_EQ(summary["labels"].get<int64_t>(), n_demo + t.size());
  json curve = read_json(run / "dagger" / "curve.json");
  ASSERT_EQ(curve.size(), 3u);  // round 0 (BC) + 2 rounds
  EXPECT_EQ(curve[0]["labels"].get<int64_t>(), n_demo);
  int64_t round_steps[3] = {0, 0, 0};
  for (std::size_t e = 0; e < agg.episodes().size(); ++e)
    round_steps[agg.episodes()[e].seed < 103 ? 1 : 2] += agg.episodes()[e].length;
  EXPECT_EQ(curve[1]["new_labels"].get<int64_t>(), round_steps[1]);
  EXPECT_EQ(curve[2]["new_labels"].get<int64_t>(), round_steps[2]);
  EXPECT_EQ(curve[2]["labels"].get<int64_t>(), n_demo + round_steps[1] + round_steps[2]);
  EXPECT_DOUBLE_EQ(curve[1]["beta"].get<double>(), 0.5);
  EXPECT_DOUBLE_EQ(curve[2]["beta"].get<double>(), 0.25);
  // The mixture: some steps by the expert, most by the learner (beta 0.5, then 0.25).
  EXPECT_GT(curve[1]["expert_step_fraction"].get<double>(), 0.2);
  EXPECT_LT(curve[1]["expert_step_fraction"].get<double>(), 0.8);
  for (const auto& r : curve) {
    EXPECT_TRUE(r.contains("eval"));
    EXPECT_EQ(r["eval"]["episodes"].get<int>(), 3);
    EXPECT_GT(r["shift"]["learner_states"].get<int64_t>(), 0);
    EXPECT_GT(r["shift"]["expert_states"].get<int64_t>(), 0);  // the last demo episode is held out
  }
  // The learner checkpoint loads and acts.
  auto learner = il::load_policy(run / "dagger" / "policy", reg);
  EXPECT_EQ(learner->component().plugin, "mlp");
  // Metrics per round with the documented names.
  int rounds_logged = 0;
  for (const auto& rec : il::read_metrics(run / "metrics.jsonl")) {
    if (rec.stage != "dagger") continue;
    std::map<std::string, double> m(rec.values.begin(), rec.values.end());
    if (!m.count("dagger/round")) continue;
    ++rounds_logged;
    for (const char* k : {"dagger/beta", "dagger/labels", "eval/mean_reward", "eval/ci95_low", "eval/ci95_high",
                          "shift/expert_states_loss", "shift/learner_states_loss"})
      EXPECT_TRUE(m.count(k)) << k;
  }
  EXPECT_EQ(rounds_logged, 3);
}

// beta = 1: the expert drives every step, so the executed actions are the labels.
TEST(Imitation, MixtureWithBetaOneIsTheExpert) {
  il::nn::configure_torch(1);
  Mixture mx;
  im::MixtureOptions o;
  o.beta = 1.0;
  o.parallel_envs = 2;
  auto roll = im::rollout_labelled(*mx.learner, *mx.expert, mx.envs, {1, 2, 3}, o);
  EXPECT_EQ(roll.expert_steps, roll.steps);
  EXPECT_EQ(roll.data.size(), roll.steps);
  ASSERT_EQ(roll.episode_rows.size(), 3u);
  // Same episodes as the expert alone: rewards equal an expert rollout.
  o.beta = 0.0;
  auto alone = im::rollout_labelled(*mx.expert, *mx.expert, mx.envs, {1, 2, 3}, o);
  for (std::size_t i = 0; i < 3; ++i) EXPECT_DOUBLE_EQ(roll.episodes[i].reward, alone.episodes[i].reward);
}

TEST(Imitation, MixtureWithBetaZeroTakesNoExpertStep) {
  il::nn::configure_torch(1);
  Mixture mx;
  im::MixtureOptions o;
  o.parallel_envs = 2;
  o.beta = 0.0;
  auto learner_only = im::rollout_labelled(*mx.learner, *mx.expert, mx.envs, {1, 2, 3}, o);
  EXPECT_EQ(learner_only.expert_steps, 0);
}

// The end-to-end mini study: every stage's outputs exist and parse.
TEST(Imitation, MiniStudyEndToEndFinishesEveryStageWithItsOutputs) {
  TempDir d;
  auto t0 = std::chrono::steady_clock::now();
  auto [rc, out] = run_command(il::test::runner() + " " + il::test::source_dir().string() +
                               "/configs/dagger_mini.yaml results_dir=" + (d.path / "results").string());
  ASSERT_EQ(rc, 0) << out;
  double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("mini study: %.1f s\n", wall);
  fs::path run = run_dir_of(d.path / "results", "dagger_mini");
  il::PluginRegistry reg({il::test::plugin_dir()});
  json summary = read_json(run / "summary.json");
  for (const char* st : {"eval_expert", "demos", "bc", "eval_bc", "shift_bc", "dagger", "eval_dagger"})
    EXPECT_EQ(summary["stages"][st]["status"], "done") << st;
  for (const char* st : {"eval_expert", "eval_bc", "eval_dagger"}) {
    json e = read_json(run / st / "eval.json");
    EXPECT_EQ(e["episodes"].get<int>(), 3) << st;
    for (const char* k : {"mean_reward", "std_reward", "ci95_low", "ci95_high", "episode_metrics", "per_episode"})
      EXPECT_TRUE(e.contains(k)) << st << " " << k;
    // CarRacing's declared metrics, summarised over the 3 episodes.
    ASSERT_EQ(e["episode_metrics"].size(), 2u) << st;
    EXPECT_EQ(e["episode_metrics"][0]["key"], "tiles_visited") << st;
    EXPECT_EQ(e["episode_metrics"][1]["key"], "lap_finished") << st;
    EXPECT_EQ(e["episode_metrics"][1]["kind"], "rate") << st;
    EXPECT_EQ(e["episode_metrics"][1]["episodes"], 3) << st;
  }
  il::Dataset demos = il::Dataset::load(run / "demos" / "dataset");
  EXPECT_EQ(demos.episodes().size(), 6u);
  EXPECT_TRUE(fs::is_regular_file(run / "demos" / "samples.png"));
  EXPECT_EQ(il::load_policy(run / "bc" / "policy", reg)->component().plugin, "cnn");
  EXPECT_EQ(il::load_policy(run / "dagger" / "policy", reg)->component().plugin, "cnn");
  json bc = summary["stages"]["bc"];
  EXPECT_GT(bc["bench"]["raw_samples_per_s"].get<double>(), 0);
  EXPECT_GT(bc["bench"]["pipeline_samples_per_s"].get<double>(), 0);
  json shift = read_json(run / "shift_bc" / "shift.json");
  EXPECT_GT(shift["expert_states"].get<int64_t>(), 0);
  EXPECT_GT(shift["learner_states"].get<int64_t>(), 0);
  EXPECT_TRUE(shift["learner_states_loss"].is_number());
  json curve = read_json(run / "dagger" / "curve.json");
  EXPECT_EQ(curve.size(), 2u);
  il::Dataset agg = il::Dataset::load(run / "dagger" / "dagger_dataset");
  EXPECT_EQ(agg.episodes().size(), 4u);
  EXPECT_FALSE(il::read_metrics(run / "metrics.jsonl").empty());
  // Where each stage's time went (summary time_split) and the samples bin/peak_bench divides by.
  EXPECT_EQ(bc["training_samples"].get<int64_t>(),
            bc["epochs_run"].get<int64_t>() * bc["train_transitions"].get<int64_t>());
  json dg = summary["stages"]["dagger"];
  EXPECT_GT(dg["training_samples"].get<int64_t>(), 0);
  const std::map<std::string, std::vector<std::string>> categories = {
      {"bc", {"loading", "benchmark", "training", "validation"}},
      {"dagger", {"training", "validation", "rollouts", "evaluation", "diagnostics", "loading"}},
      {"demos", {"rollouts"}},
      {"eval_bc", {"evaluation"}},
      {"shift_bc", {"diagnostics", "loading"}}};
  for (const auto& [st, keys] : categories) {
    const json& split = summary["stages"][st]["time_split"];
    double sum = 0;
    for (const auto& k : keys) {
      ASSERT_TRUE(split[k].is_number()) << st << " " << k;
      EXPECT_GE(split[k].get<double>(), 0) << st << " " << k;
      sum += split[k].get<double>();
    }
    EXPECT_GT(split[keys.size() > 2 ? "training" : keys[0]].get<double>(), 0) << st;
    EXPECT_LE(sum, summary["stages"][st]["wall_time_s"].get<double>()) << st;
  }
  // peak_bench reads the run: both training stages against the measured peak, every category.
  const fs::path peak_json = d.path / "peak.json";
  auto pb = il::test::run_command(
      il::test::shell_quote((fs::path(il::test::runner()).parent_path() / "peak_bench").string()) +
      " --threads 1 --json " + il::test::shell_quote(peak_json.string()) + " " + il::test::shell_quote(run.string()));
  ASSERT_EQ(pb.status, 0) << pb.output;
  json peak = read_json(peak_json);
  EXPECT_GT(peak["peak_gflops"].get<double>(), 0);
  // Both kernel sets measured (each in its own process), the peak the larger of the two.
  ASSERT_EQ(peak["kernels"].size(), 2u) << peak.dump();
  EXPECT_NE(peak["kernels"][0]["kernels"], peak["kernels"][1]["kernels"]);
  EXPECT_DOUBLE_EQ(peak["peak_gflops"].get<double>(), std::max(peak["kernels"][0]["peak_gflops"].get<double>(),
                                                               peak["kernels"][1]["peak_gflops"].get<double>()));
  ASSERT_EQ(peak["training"].size(), 2u) << peak.dump();
  for (const auto& t : peak["training"]) {
    EXPECT_NEAR(t["mflop_per_sample"].get<double>(), 53.11, 0.01) << t.dump();  // the tutorial's cnn
    EXPECT_GT(t["share_of_peak"].get<double>(), 0) << t.dump();
  }
  EXPECT_TRUE(peak["run"]["categories"]["training"]["share"].is_number());
}

// A saved learner replaces bc's and dagger's default `policy` (cnn, which reads pixels): on a
// state-only env a spec giving only `checkpoint` validates, resolves without the default and
// trains; giving both is an error naming the key.
TEST(Imitation, ACheckpointReplacesTheDefaultLearnerOnAStateOnlyEnv) {
  TempDir d;
  const std::string spec = R"(experiment: warm_pm
seed: 1
threads: 2
env: {plugin: point_mass, max_steps: 20}
stages: [demos, pre, bc, dagger]
demos: {plugin: collect, policy: {plugin: reach_controller}, seeds: "0:4"}
pre: {plugin: bc, dataset: "@demos/dataset", policy: {plugin: mlp, layers: [8]}, epochs: 2}
bc: {plugin: bc, dataset: "@demos/dataset", checkpoint: "@pre/policy", epochs: 2}
dagger:
  plugin: dagger
  checkpoint: "@bc/policy"
  expert: {plugin: reach_controller}
  rounds: 1
  episodes_per_round: 2
  warm_start: false
  epochs: 1
  eval_seeds: "1000:1002"
  shift: false
)";
  il::ExperimentSpec s = il::parse_spec(spec, "warm.yaml", {}, registry());
  for (const char* st : {"bc", "dagger"}) {
    EXPECT_FALSE(s.stage(st)->component.params.has("policy")) << st;
  }
  EXPECT_EQ(s.resolved_yaml.find("cnn"), std::string::npos) << s.resolved_yaml;

  const fs::path run = run_spec(d, spec, "warm_pm");
  ASSERT_FALSE(run.empty());
  // warm_start false retrains a fresh object of the checkpoint's plugin each round.
  for (const char* st : {"bc", "dagger"})
    EXPECT_EQ(il::load_policy(run / st / "policy", registry())->component().plugin, "mlp") << st;

  try {
    il::parse_spec(spec, "warm.yaml", {"bc.policy={plugin: mlp}"}, registry());
    FAIL() << "both policy and checkpoint were accepted";
  } catch (const il::SpecErrors& e) {
    EXPECT_NE(std::string(e.what()).find("bc.policy: give 'policy' or 'checkpoint', not both"), std::string::npos)
        << e.what();
  }
}

// DAgger's round selection: with select_seeds the learner is scored after every round, and the
// stage's policy is the best round's (an evaluation of the saved policy on the same tracks gives
// exactly that round's score, the best of all rounds).
TEST(Imitation, DaggerKeepsTheRoundThatScoresBestOnTheValidationTracks) {
  TempDir d;
  // A large per-round learning rate makes the rounds uneven: here round 2 scores best, so the
  // saved policy is an earlier round's weights put back.
  const std::string spec = R"(experiment: select_pm
seed: 3
threads: 2
env: {plugin: point_mass, max_steps: 25}
stages: [demos, dagger, check]
demos: {plugin: collect, policy: {plugin: reach_controller}, seeds: "0:3"}
dagger:
  plugin: dagger
  dataset: "@demos/dataset"
  policy: {plugin: mlp, layers: [8]}
  expert: {plugin: reach_controller}
  rounds: 3
  episodes_per_round: 2
  bc_epochs: 30
  bc_learning_rate: 0.003
  epochs: 1
  learning_rate: 1
  lr_decay: 0.9
  eval_seeds: "1000:1002"
  select_seeds: "5000:5004"
  shift: false
check: {plugin: evaluator, checkpoint: "@dagger/policy", seeds: "5000:5004"}
)";
  const fs::path run = run_spec(d, spec, "select_pm");
  ASSERT_FALSE(run.empty());
  json dg = read_json(run / "summary.json")["stages"]["dagger"];
  json curve = read_json(run / "dagger" / "curve.json");
  ASSERT_EQ(curve.size(), 4u);  // round 0 (the initial BC) and 3 rounds
  double best = -1e300;
  for (const auto& r : curve) best = std::max(best, r["select_mean_reward"].get<double>());
  const int64_t sel = dg["selected_round"].get<int64_t>();
  EXPECT_LT(sel, 3) << "the last round was best: this spec no longer tests putting weights back";
  EXPECT_EQ(curve[static_cast<std::size_t>(sel)]["select_mean_reward"].get<double>(), best);
  EXPECT_EQ(dg["selected_validation_reward"].get<double>(), best);
  EXPECT_EQ(read_json(run / "check" / "eval.json")["mean_reward"].get<double>(), best);
}

// DAgger's weight averaging: with average_from the stage's policy is the element-wise mean of the
// weights of the rounds from that one on, which save_rounds writes as checkpoints of their own.
TEST(Imitation, DaggerAveragesTheWeightsOfTheLastRoundsAndSavesEachRound) {
  TempDir d;
  const std::string spec = R"(experiment: average_pm
seed: 5
threads: 2
env: {plugin: point_mass, max_steps: 25}
stages: [demos, dagger]
demos: {plugin: collect, policy: {plugin: reach_controller}, seeds: "0:3"}
dagger:
  plugin: dagger
  dataset: "@demos/dataset"
  policy: {plugin: mlp, layers: [8]}
  expert: {plugin: reach_controller}
  rounds: 3
  episodes_per_round: 2
  bc_epochs: 5
  epochs: 2
  learning_rate: 0.01
  eval_seeds: "1000:1002"
  save_rounds: true
  average_from: 2
  shift: false
)";
  const fs::path run = run_spec(d, spec, "average_pm");
  ASSERT_FALSE(run.empty());
  json dg = read_json(run / "summary.json")["stages"]["dagger"];
  EXPECT_EQ(dg["averaged_rounds"], json::array({2, 3}));
  EXPECT_TRUE(dg.contains("final_eval"));
  auto& reg = registry();
  auto params = [&](const fs::path& dir) {
    auto p = il::load_policy(dir, reg);
    auto* net = dynamic_cast<il::nn::ActionRegressor*>(p.get());
    EXPECT_NE(net, nullptr);
    std::vector<torch::Tensor> out;
    for (auto& t : net->module().parameters()) out.push_back(t.detach().clone());
    return out;
  };
  for (int r = 1; r <= 3; ++r)
    EXPECT_TRUE(il::is_policy_checkpoint(run / "dagger" / "rounds" / ("round_" + std::to_string(r)))) << r;
  const auto r2 = params(run / "dagger" / "rounds" / "round_2"), r3 = params(run / "dagger" / "rounds" / "round_3");
  const auto avg = params(run / "dagger" / "policy");
  ASSERT_EQ(avg.size(), r2.size());
  bool rounds_differ = false;
  for (std::size_t k = 0; k < avg.size(); ++k) {
    auto want = ((r2[k].to(torch::kFloat64) + r3[k].to(torch::kFloat64)) / 2.0).to(avg[k].scalar_type());
    EXPECT_TRUE(torch::equal(avg[k], want)) << "tensor " << k;
    rounds_differ = rounds_differ || !torch::equal(r2[k], r3[k]);
  }
  EXPECT_TRUE(rounds_differ) << "rounds 2 and 3 have the same weights: the average is not tested";
  // One rule for the policy's weights: averaging and validation-track selection exclude each other.
  try {
    il::parse_spec(spec, "average.yaml", {"dagger.select_seeds=5000:5004"}, reg);
    FAIL() << "average_from with select_seeds was accepted";
  } catch (const il::SpecErrors& e) {
    EXPECT_NE(std::string(e.what()).find("average_from and select_seeds"), std::string::npos) << e.what();
  }
}

// Too few rollout seeds for rounds x episodes_per_round is a spec error at validation, not a
// failure after BC has trained.
TEST(Imitation, DaggerWithTooFewRolloutSeedsIsRefusedAtValidation) {
  const std::string spec = R"(experiment: few
env: {plugin: point_mass, max_steps: 20}
stages: [demos, dagger]
demos: {plugin: collect, policy: {plugin: reach_controller}, seeds: "0:2"}
dagger: {plugin: dagger, dataset: "@demos/dataset", policy: {plugin: mlp}, expert: {plugin: reach_controller},
         rounds: 3, episodes_per_round: 4, seeds: "0:12"}
)";
  EXPECT_NO_THROW(il::parse_spec(spec, "few.yaml", {}, registry()));
  try {
    il::parse_spec(spec, "few.yaml", {"dagger.rounds=4"}, registry());
    FAIL() << "16 episodes from 12 seeds were accepted";
  } catch (const il::SpecErrors& e) {
    EXPECT_NE(std::string(e.what()).find("seeds: holds 12 seeds, rounds x episodes_per_round = 16 needed"),
              std::string::npos)
        << e.what();
  }
}
