// il_nn and the torch plugins: PPO maths against hand-computed values, the Gaussian against its
// closed form, the normaliser's statistics, checkpoint and TorchScript round trips, the BC
// network's parameter count and action mappings, a short PPO run on point_mass that must beat the
// untrained policy, and a killed PPO training that resumes from its checkpoint.
#include <ATen/Parallel.h>
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <torch/script.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <future>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>

#include "il/checkpoint.h"
#include "il/files.h"
#include "il/nn/export.h"
#include "il/nn/ppo_math.h"
#include "il/nn/torch_policy.h"
#include "il/progress.h"
#include "il/registry.h"
#include "il/spec.h"
#include "il/threadpool.h"
#include "il_test/support.h"

namespace fs = std::filesystem;
using torch::Tensor;

namespace {

using il::test::registry;
using il::test::TempDir;

struct Spaces {
  il::ObservationSpace obs;
  il::ActionSpace act;
};
Spaces state_spaces() {  // point_mass-like
  Spaces s;
  s.obs.parts.push_back({"state", il::Box{{6}, il::DType::Float32, {-4.0f}, {4.0f}}});
  s.act.box = il::Box{{2}, il::DType::Float32, {-1.0f}, {1.0f}};
  return s;
}
Spaces pixel_spaces() {  // car_racing-like
  Spaces s;
  s.obs.parts.push_back({"pixels", il::Box{{96, 96, 3}, il::DType::UInt8, {0}, {255}}});
  s.act.box = il::Box{{3}, il::DType::Float32, {-1, 0, 0}, {1, 1, 1}};
  return s;
}

std::shared_ptr<il::Policy> make_policy(const std::string& yaml, const Spaces& s) {
  auto spec = il::component_from_yaml(yaml, il::PluginKind::Policy, "test", registry());
  il::CreateContext ctx{&s.obs, &s.act};
  return registry().create_as<il::Policy>(spec, ctx);
}

il::ObservationBatch random_batch(const il::ObservationSpace& space, int64_t n, int seed) {
  il::ObservationBatch b(space, n);
  torch::manual_seed(seed);
  auto t = il::nn::part_tensor(b, 0);
  if (t.scalar_type() == torch::kUInt8)
    t.copy_(torch::randint(0, 256, t.sizes()).to(torch::kUInt8));
  else
    t.copy_(torch::randn(t.sizes()) * 2);
  return b;
}

std::vector<float> act(il::Policy& p, const il::ObservationBatch& b, int64_t act_dim) {
  std::vector<float> a(static_cast<std::size_t>(b.size() * act_dim));
  p.act(b, a, true);
  return a;
}

// The policy loss and d loss / d log-prob of one sample with advantage `adv` and log ratio
// `log_ratio` (no advantage normalisation, no value loss).
std::pair<double, double> pg_loss_and_grad(double adv, double log_ratio) {
  il::nn::PpoLossOptions o;
  o.normalize_advantage = false;
  o.vf_coef = 0;
  Tensor logp = torch::full({1}, log_ratio, torch::requires_grad());
  Tensor z = torch::zeros({1});
  auto l = il::nn::ppo_loss(logp, z, torch::full({1}, adv), z, z, z, z, o);
  l.loss.backward();
  return std::pair{l.pg_loss.item<double>(), logp.grad().item<double>()};
}

// Mean (0.5, -1), standard deviations (2, 1).
il::nn::DiagGaussian test_gaussian() {
  return {torch::tensor({0.5f, -1.f}).view({1, 2}), torch::tensor({std::log(2.f), 0.f})};
}

// The policies whose checkpoints are round-tripped, with their spaces.
std::vector<std::pair<std::string, Spaces>> round_trip_policies() {
  return {{"{plugin: mlp_actor_critic, normalize_observations: true}", state_spaces()},
          {"plugin: cnn", pixel_spaces()},
          {"plugin: cnn_actor_critic", pixel_spaces()}};
}

// A policy with perturbed weights, its deterministic actions on a random batch, and the policy
// loaded back from its checkpoint (saved under `dir`).
struct RoundTrip {
  std::shared_ptr<il::Policy> policy, loaded;
  il::ObservationBatch batch;
  int64_t dim = 0;
  std::vector<float> actions;

  RoundTrip(const std::string& yaml, const Spaces& spaces, const fs::path& dir) : policy(make_policy(yaml, spaces)) {
    auto* tp = dynamic_cast<il::nn::TorchPolicy*>(policy.get());
    EXPECT_NE(tp, nullptr) << yaml;
    if (!tp) throw std::runtime_error(yaml + " is not a TorchPolicy");
    {  // perturb the weights (and normaliser) so that a load of fresh defaults would show
      torch::NoGradGuard ng;
      for (auto& t : tp->module().parameters()) t.add_(torch::randn(t.sizes()) * 0.05);
      if (auto* ac = dynamic_cast<il::nn::ActorCritic*>(policy.get()); ac && ac->obs_normalizer())
        ac->obs_normalizer()->update(torch::randn({10, 6}) * 3 + 2);
    }
    batch = random_batch(spaces.obs, 5, 7);
    dim = spaces.act.dim();
    actions = act(*policy, batch, dim);
    fs::path checkpoint = dir / policy->component().plugin;
    il::save_policy(*policy, checkpoint, spaces.obs, spaces.act);
    loaded = il::load_policy(checkpoint, registry());
  }
};

}  // namespace

TEST(Gae, MatchesHandComputedValuesWithTruncationTerminationAndReset) {
  // Copy 0: step 1 ends by truncation (its reward already holds the gamma * V(final obs)
  // bootstrap), step 2 is the reset transition, step 3 terminates. Copy 1 never ends.
  const double g = 0.5, l = 0.5;
  Tensor rew = torch::tensor({1.f, 1.f, 2.f, 1.f, 0.f, 1.f, 2.f, 1.f, 3.f, 1.f}).view({5, 2});
  Tensor val = torch::tensor({1.f, 0.f, 1.f, 0.f, 9.f, 0.f, 1.f, 0.f, 2.f, 0.f}).view({5, 2});
  Tensor done = torch::tensor({0.f, 0.f, 1.f, 0.f, 0.f, 0.f, 1.f, 0.f, 0.f, 0.f}).view({5, 2});
  Tensor valid = torch::ones({5, 2}, torch::kBool);
  valid[2][0] = false;
  Tensor last = torch::tensor({4.f, 0.f});
  Tensor adv = il::nn::compute_gae(rew, val, done, valid, last, g, l);
  // Copy 0 by hand: t4 delta = 3 + 0.5*4 - 2 = 3; t3 (terminal) 2 - 1 = 1; t2 skipped;
  // t1 (truncated) 2 - 1 = 1; t0 delta = 1 + 0.5*1 - 1 = 0.5, adv = 0.5 + 0.25*1 = 0.75.
  std::vector<float> want0 = {0.75f, 1.f, 0.f, 1.f, 3.f};
  // Copy 1: delta = 1 everywhere, adv_t = 1 + 0.25 adv_{t+1}.
  std::vector<float> want1 = {1.33203125f, 1.328125f, 1.3125f, 1.25f, 1.f};
  for (int t = 0; t < 5; ++t) {
    EXPECT_NEAR(adv[t][0].item<float>(), want0[t], 1e-6) << "t=" << t;
    EXPECT_NEAR(adv[t][1].item<float>(), want1[t], 1e-6) << "t=" << t;
  }
}

// Positive advantage, ratio 1: loss -A, gradient pushes log-prob up (negative gradient).
TEST(PpoLoss, PositiveAdvantageAtRatioOneRaisesTheLogProb) {
  auto [loss, grad] = pg_loss_and_grad(2.0, 0.0);
  EXPECT_NEAR(loss, -2.0, 1e-6);
  EXPECT_NEAR(grad, -2.0, 1e-6);
}

// Ratio 1.5 > 1 + clip with A > 0: clipped, loss -1.2 A, no gradient.
TEST(PpoLoss, RatioAboveTheClipWithPositiveAdvantageIsClippedWithoutGradient) {
  auto [loss, grad] = pg_loss_and_grad(2.0, std::log(1.5));
  EXPECT_NEAR(loss, -2.4, 1e-6);
  EXPECT_EQ(grad, 0.0);
}

// Negative advantage: gradient pushes log-prob down.
TEST(PpoLoss, NegativeAdvantageAtRatioOneLowersTheLogProb) {
  EXPECT_NEAR(pg_loss_and_grad(-1.0, 0.0).second, 1.0, 1e-6);
}

// Negative advantage, clipped below 1 - clip: no gradient.
TEST(PpoLoss, RatioBelowTheClipWithNegativeAdvantageIsClippedWithoutGradient) {
  auto [loss, grad] = pg_loss_and_grad(-1.0, std::log(0.5));
  EXPECT_NEAR(loss, 0.8, 1e-6);
  EXPECT_EQ(grad, 0.0);
}

// Ratio 0.5 with A > 0 is not clipped (pessimistic bound): gradient still flows.
TEST(PpoLoss, RatioBelowTheClipWithPositiveAdvantageKeepsItsGradient) {
  EXPECT_NEAR(pg_loss_and_grad(1.0, std::log(0.5)).second, -0.5, 1e-6);
}

// Clip fraction, approx KL, value clipping.
TEST(PpoLoss, ReportsTheClipFractionTheApproxKlAndTheClippedValueLoss) {
  Tensor logp = torch::tensor({0.0f, std::log(1.5f)}), z = torch::zeros({2});
  il::nn::PpoLossOptions o2;
  o2.clip_range_vf = 0.5;
  auto l = il::nn::ppo_loss(logp, z, torch::tensor({1.f, -1.f}), torch::tensor({2.f, 0.f}), z,
                            torch::tensor({1.f, 1.f}), z, o2);
  EXPECT_NEAR(l.clip_fraction, 0.5, 1e-9);
  EXPECT_NEAR(l.approx_kl, 0.5 * (0.5 - std::log(1.5)), 1e-6);
  EXPECT_NEAR(l.value_loss.item<double>(), 0.5 * (0.25 + 1.0), 1e-6);  // value 2 clipped to 0.5
}

TEST(Gaussian, LogProbAndEntropyMatchTheClosedForm) {
  il::nn::DiagGaussian d = test_gaussian();
  Tensor x = torch::tensor({1.f, 0.f}).view({1, 2});
  const double c = 0.5 * std::log(2 * M_PI);
  double want = (-0.5 * 0.25 * 0.25 - std::log(2.0) - c) + (-0.5 - c);
  EXPECT_NEAR(d.log_prob(x).item<double>(), want, 1e-5);
  EXPECT_NEAR(d.entropy().item<double>(), 2 * (0.5 + c) + std::log(2.0), 1e-5);
}

// Samples have the right moments.
TEST(Gaussian, SamplesHaveTheDistributionsMeanAndStd) {
  il::nn::DiagGaussian d = test_gaussian();
  il::nn::DiagGaussian big{torch::zeros({20000, 2}) + torch::tensor({0.5f, -1.f}), d.log_std};
  at::Generator gen = at::detail::createCPUGenerator(1);
  Tensor s = big.sample(gen);
  EXPECT_NEAR(s.mean(0)[0].item<double>(), 0.5, 0.05);
  EXPECT_NEAR(s.std(0)[0].item<double>(), 2.0, 0.05);
  EXPECT_NEAR(s.std(0)[1].item<double>(), 1.0, 0.03);
}

TEST(RunningMeanStd, MatchesTheStatisticsOfAllBatches) {
  il::nn::RunningMeanStd rms(std::vector<int64_t>{2});
  torch::manual_seed(3);
  Tensor a = torch::randn({7, 2}) * 3 + 1, b = torch::randn({13, 2}) - 2;
  rms->update(a);
  rms->update(b);
  Tensor all = torch::cat({a, b}).to(torch::kFloat64);
  EXPECT_TRUE(torch::allclose(rms->mean, all.mean(0), 1e-4, 1e-4));
  EXPECT_TRUE(torch::allclose(rms->var, all.var(0, false), 1e-3, 1e-4));
  EXPECT_NEAR(rms->count.item<double>(), 20.0001, 1e-9);
}

TEST(RunningMeanStd, NormalizeClipsAtTen) {
  il::nn::RunningMeanStd rms(std::vector<int64_t>{2});
  torch::manual_seed(3);
  rms->update(torch::randn({7, 2}) * 3 + 1);
  rms->update(torch::randn({13, 2}) - 2);
  Tensor n = rms->normalize(torch::tensor({1e6f, -1e6f}).view({1, 2}));
  EXPECT_FLOAT_EQ(n[0][0].item<float>(), 10.f);  // clip 10
  EXPECT_FLOAT_EQ(n[0][1].item<float>(), -10.f);
}

TEST(Policies, CnnHasTheTutorialParameterCount) {
  auto p = make_policy("plugin: cnn", pixel_spaces());
  auto* tp = dynamic_cast<il::nn::TorchPolicy*>(p.get());
  ASSERT_NE(tp, nullptr);
  int64_t n = 0;
  for (const auto& t : tp->module().parameters()) n += t.numel();
  EXPECT_EQ(n, 1125539);
  EXPECT_EQ(p->observation_part(), "pixels");
  EXPECT_NE(dynamic_cast<il::nn::ActionRegressor*>(p.get()), nullptr);
}

// A torch policy made in a stage runs with that stage's threads, whatever an earlier stage of the
// process set (a trainer's torch_threads): evaluating a checkpoint in a resumed run, with
// `--only` or with `runner evaluate` then gives the numbers of the uninterrupted run. Within a
// stage a trainer's own setting stays.
TEST(Policies, ATorchPolicyRunsWithItsStagesThreadsNotAnEarlierStages) {
  il::begin_compute_scope(2);
  il::nn::configure_torch(1);  // e.g. PPO with torch_threads: 1
  EXPECT_EQ(at::get_num_threads(), 1);
  il::begin_compute_scope(2);  // the next stage (StageContext's constructor)
  auto p = make_policy("plugin: mlp", state_spaces());
  EXPECT_EQ(at::get_num_threads(), 2);
  EXPECT_EQ(il::nn::configured_threads(), 2);
  il::nn::configure_torch(1);  // a trainer of this stage sets its own
  auto q = make_policy("plugin: mlp", state_spaces());
  EXPECT_EQ(at::get_num_threads(), 1) << "a policy made later in the stage overrode the trainer's setting";
  il::begin_compute_scope(1);
  il::nn::configure_torch(1);  // as the other tests expect
}

// il_nn's own at::parallel_for loops (the packed linear layer at inference, the fused Adam step)
// spread over torch's threads: ATen's header runs them serially in a library built without
// OpenMP, which left one of two cores spinning through them.
TEST(Runtime, IlNnParallelLoopsUseEveryTorchThread) {
  il::nn::configure_torch(2);
  EXPECT_EQ(il::nn::parallel_for_threads(), 2);
  il::nn::configure_torch(1);  // as the other tests expect
  EXPECT_EQ(il::nn::parallel_for_threads(), 1);
}

// Actions are in the bounds; clip mapping: gas/brake = max(tanh, 0).
TEST(Policies, CnnClipMappingKeepsActionsInTheBox) {
  auto p = make_policy("plugin: cnn", pixel_spaces());
  auto b = random_batch(pixel_spaces().obs, 4, 1);
  auto a = act(*p, b, 3);
  for (int i = 0; i < 4; ++i) {
    EXPECT_GE(a[i * 3 + 1], 0.f);
    EXPECT_GE(a[i * 3 + 2], 0.f);
    EXPECT_LE(std::fabs(a[i * 3]), 1.f);
  }
}

TEST(Policies, CnnAffineMappingMapsTheNetworkRangeOntoTheActionBoxAndBack) {
  auto affine_policy = make_policy("{plugin: cnn, action_mapping: affine}", pixel_spaces());
  auto* affine = dynamic_cast<il::nn::ActionRegressor*>(affine_policy.get());
  ASSERT_NE(affine, nullptr);
  Tensor y = torch::tensor({-1.f, -1.f, 0.f}).view({1, 3});
  EXPECT_TRUE(torch::allclose(affine->to_env(y), torch::tensor({-1.f, 0.f, 0.5f}).view({1, 3})));
  EXPECT_TRUE(torch::allclose(affine->to_network(affine->to_env(y)), y));
}

TEST(Policies, CheckpointRoundTripGivesTheSameActions) {
  TempDir d;
  for (const auto& [yaml, spaces] : round_trip_policies()) {
    RoundTrip rt(yaml, spaces, d.path);
    auto a2 = act(*rt.loaded, rt.batch, rt.dim);
    ASSERT_EQ(rt.actions.size(), a2.size());
    for (std::size_t i = 0; i < rt.actions.size(); ++i) EXPECT_FLOAT_EQ(rt.actions[i], a2[i]) << yaml << " " << i;
    auto fresh = make_policy(yaml, spaces);
    EXPECT_NE(act(*fresh, rt.batch, rt.dim), rt.actions) << yaml;
  }
}

// TorchScript export reproduces the deterministic actions.
TEST(Policies, TorchScriptExportOfALoadedCheckpointGivesTheSameActions) {
  TempDir d;
  for (const auto& [yaml, spaces] : round_trip_policies()) {
    RoundTrip rt(yaml, spaces, d.path);
    fs::path pt = d.path / (rt.policy->component().plugin + ".pt");
    il::nn::export_torchscript(*dynamic_cast<il::nn::TorchPolicy*>(rt.loaded.get()), pt);
    auto m = torch::jit::load(pt.string());
    Tensor y = m.forward({il::nn::part_tensor(rt.batch, 0)}).toTensor();
    ASSERT_EQ(y.numel(), static_cast<int64_t>(rt.actions.size()));
    for (std::size_t i = 0; i < rt.actions.size(); ++i)
      EXPECT_NEAR(y.flatten()[static_cast<int64_t>(i)].item<float>(), rt.actions[i], 1e-5) << yaml;
  }
}

TEST(Ppo, ShortRunOnPointMassBeatsTheUntrainedPolicy) {
  il::Progress::set_quiet(true);
  TempDir d;
  const char* spec = R"(experiment: ppo_test
seed: 0
env: {plugin: point_mass, max_steps: 100}
stages: [untrained, train, trained]
untrained: {plugin: evaluator, policy: {plugin: mlp_actor_critic}, seeds: "100:130"}
train: {plugin: ppo, total_timesteps: 16384, n_envs: 8, n_steps: 256, batch_size: 256, learning_rate: 0.001, checkpoint_every: 2}
trained: {plugin: evaluator, checkpoint: "@train/policy", seeds: "100:130"}
)";
  // Through the runner binary, like a user runs it.
  struct Run {
    fs::path run_dir;
  } ro{d.path / "run"};
  il::write_file_atomic(d.path / "spec.yaml", spec);
  std::string cmd = il::test::runner() + " run " + (d.path / "spec.yaml").string() + " --run-dir " +
                    ro.run_dir.string() + " --plugin-path " + il::test::plugin_dir().string() + " > " +
                    (d.path / "out.txt").string() + " 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << il::read_file(d.path / "out.txt");
  auto summary = nlohmann::json::parse(il::read_file(ro.run_dir / "summary.json"));
  double before = summary["stages"]["untrained"]["mean_reward"], after = summary["stages"]["trained"]["mean_reward"];
  EXPECT_GT(after, before + 20) << "untrained " << before << ", trained " << after;
  EXPECT_TRUE(fs::exists(ro.run_dir / "train" / "checkpoint" / "state.json"));
  // Every SB3 metric is logged.
  std::string metrics = il::read_file(ro.run_dir / "metrics.jsonl");
  for (auto k : {"train/std", "train/value_loss", "train/explained_variance", "train/entropy_loss",
                 "train/policy_gradient_loss", "train/approx_kl", "train/clip_fraction", "train/loss",
                 "train/learning_rate", "rollout/ep_rew_mean", "rollout/ep_len_mean", "time/fps"})
    EXPECT_NE(metrics.find(k), std::string::npos) << k;
}

// A training killed with SIGKILL (no chance to save anything) resumes from its last periodic
// checkpoint: `runner resume` continues at the checkpoint's timestep count, not from zero, and
// finishes the budget.
TEST(Ppo, KilledTrainingResumesFromItsLastCheckpoint) {
  il::Progress::set_quiet(true);
  TempDir d;
  const int64_t total = 100 * 512;  // whole rollouts of 4 x 128
  il::write_file_atomic(d.path / "spec.yaml",
                        "experiment: ppo_resume\nseed: 0\nenv: {plugin: point_mass, max_steps: 100}\n"
                        "stages: [train]\ntrain: {plugin: ppo, total_timesteps: " +
                            std::to_string(total) +
                            ", n_envs: 4, n_steps: 128, batch_size: 256, checkpoint_every: 1}\n");
  const fs::path run = d.path / "run", state = run / "train" / "checkpoint" / "state.json";
  const std::string spec = (d.path / "spec.yaml").string(), rd = run.string(), out = (d.path / "out1.txt").string();
  const std::string runner_bin = il::test::runner(), plugin_dir = il::test::plugin_dir().string();
  pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    FILE* f = std::freopen(out.c_str(), "w", stderr);
    (void)f;
    execl(runner_bin.c_str(), runner_bin.c_str(), "run", spec.c_str(), "--run-dir", rd.c_str(), "--plugin-path",
          plugin_dir.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  // Kill once two checkpoints exist (the second one replaced the first atomically).
  int64_t at = 0;
  for (int i = 0; i < 6000 && at < 2 * 512; ++i) {
    usleep(10000);
    try {
      if (fs::exists(state)) at = nlohmann::json::parse(il::read_file(state)).at("num_timesteps").get<int64_t>();
    } catch (const std::exception&) {}
  }
  kill(pid, SIGKILL);
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_GE(at, 2 * 512) << il::read_file(d.path / "out1.txt");
  ASSERT_LT(at, total) << "the training finished before it could be killed";
  ASSERT_FALSE(fs::exists(run / "train" / "policy")) << "killed before the end: no final policy yet";
  const int64_t checkpoint_at = nlohmann::json::parse(il::read_file(state)).at("num_timesteps").get<int64_t>();

  std::string cmd = il::test::runner() + " resume " + rd + " --plugin-path " + il::test::plugin_dir().string() + " > " +
                    (d.path / "out2.txt").string() + " 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << il::read_file(d.path / "out2.txt");
  const std::string log = il::read_file(d.path / "out2.txt");
  EXPECT_NE(log.find("resumed from"), std::string::npos) << log;
  EXPECT_NE(log.find("at " + std::to_string(checkpoint_at) + " timesteps"), std::string::npos) << log;
  EXPECT_TRUE(fs::exists(run / "train" / "policy" / "policy.json"));
  auto summary = nlohmann::json::parse(il::read_file(run / "summary.json"));
  EXPECT_EQ(summary["stages"]["train"]["timesteps"].get<int64_t>(), total);
  // The resumed part logged only the remaining updates: its first record is past the checkpoint.
  std::istringstream lines(il::read_file(run / "metrics.jsonl"));
  int64_t prev = 0, restarts = 0, last = 0;
  for (std::string line; std::getline(lines, line);) {
    auto j = nlohmann::json::parse(line);
    if (!j.contains("train/loss")) continue;
    const int64_t step = j["step"].get<int64_t>();
    if (step <= prev) {
      ++restarts;
      EXPECT_GT(step, checkpoint_at) << "the resumed training restarted below its checkpoint";
    }
    prev = last = step;
  }
  EXPECT_LE(restarts, 1);
  EXPECT_EQ(last, total);
}

// policy.json names the architecture, model.pt holds the weights: weights of another shape are an
// error naming the file, never a network with a mix of loaded and fresh layers.
TEST(Policies, WeightsThatDoNotFitPolicyJsonAreAnErrorNamingTheFile) {
  TempDir d;
  const Spaces s = state_spaces();
  auto small = make_policy("{plugin: mlp, layers: [16]}", s);
  il::save_policy(*small, d.path / "ckpt", s.obs, s.act);
  auto meta = nlohmann::json::parse(il::read_file(d.path / "ckpt" / "policy.json"));
  const std::string text = meta.dump();
  std::string edited = text;
  const auto p = edited.find("[16]");
  ASSERT_NE(p, std::string::npos) << text;
  edited.replace(p, 4, "[32]");
  il::write_file_atomic(d.path / "ckpt" / "policy.json", edited);
  try {
    il::load_policy(d.path / "ckpt", registry());
    ADD_FAILURE() << "weights of a [16] network loaded into a [32] one";
  } catch (const il::Error& e) {
    EXPECT_NE(std::string(e.what()).find("model.pt"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("do not fit"), std::string::npos) << e.what();
  }
}

// The same spec and seed give the same untrained network: initial weights come from the seed.
TEST(Policies, UntrainedPolicyActsTheSameForTheSameSeedAndDifferentlyForAnother) {
  const Spaces s = state_spaces();
  auto make = [&](uint64_t seed) {
    auto spec = il::component_from_yaml("{plugin: mlp_actor_critic}", il::PluginKind::Policy, "test", registry());
    il::CreateContext ctx{&s.obs, &s.act, seed};
    return registry().create_as<il::Policy>(spec, ctx);
  };
  auto batch = random_batch(s.obs, 4, 3);
  const auto a = act(*make(11), batch, s.act.dim()), b = act(*make(11), batch, s.act.dim());
  EXPECT_EQ(a, b);
  EXPECT_NE(a, act(*make(12), batch, s.act.dim()));
}

// A PPO checkpoint whose episode buffer is damaged is an error naming its state.json on resume.
TEST(Ppo, DamagedCheckpointStateIsAnErrorNamingTheFile) {
  il::Progress::set_quiet(true);
  TempDir d;
  il::write_file_atomic(d.path / "spec.yaml",
                        "experiment: ppo_bad\nseed: 0\nenv: {plugin: point_mass, max_steps: 50}\n"
                        "stages: [train]\ntrain: {plugin: ppo, total_timesteps: 1024, n_envs: 4, n_steps: 128, "
                        "batch_size: 256, n_epochs: 1, checkpoint_every: 1}\n");
  const fs::path run = d.path / "run", state = run / "train" / "checkpoint" / "state.json";
  auto r = il::test::run_runner(il::test::shell_quote((d.path / "spec.yaml").string()) + " --run-dir " +
                                il::test::shell_quote(run.string()));
  ASSERT_EQ(r.status, 0) << r.output;
  ASSERT_TRUE(fs::exists(state));
  auto st = nlohmann::json::parse(il::read_file(state));
  st["ep_info"] = nlohmann::json::parse("[[1.0]]");  // a pair cut short
  il::write_file_atomic(state, st.dump());
  // As after a kill in the stage: resume continues it from the checkpoint (--from would start anew).
  auto run_state = nlohmann::json::parse(il::read_file(run / "state.json"));
  run_state["stages"]["train"]["status"] = "running";
  il::write_file_atomic(run / "state.json", run_state.dump());
  r = il::test::run_runner("resume " + il::test::shell_quote(run.string()));
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_NE(r.output.find(state.string()), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("[reward, length] pairs"), std::string::npos) << r.output;
}

// model.pt that is not a regular file: torch::load would block on a FIFO and read /dev/zero
// without end; the loader names the file and what it is. (The other input files:
// tests/framework/test_hostile_files.cpp.) Should the load block, a writer opening and closing
// the FIFO after 20 s ends it and the test fails instead of hanging; reading /dev/zero runs out of
// (capped) memory.
TEST(HostileFiles, ModelPtThatIsAFifoADeviceADirectoryOrALoopIsAnErrorNamingIt) {
  TempDir d;
  const Spaces s = state_spaces();
  il::save_policy(*make_policy("{plugin: mlp, layers: [8]}", s), d.path / "ckpt", s.obs, s.act);
  const fs::path model = d.path / "ckpt" / "model.pt";
  const std::vector<std::pair<std::string, std::function<void(const fs::path&)>>> specials = {
      {"a FIFO", [](const fs::path& p) { ASSERT_EQ(::mkfifo(p.c_str(), 0644), 0) << p; }},
      {"a character device", [](const fs::path& p) { fs::create_symlink("/dev/zero", p); }},
      {"a directory", [](const fs::path& p) { fs::create_directories(p); }},
      {"a symlink loop", [](const fs::path& p) { fs::create_symlink(p.filename(), p); }},
  };
  for (const auto& [kind, make] : specials) {
    SCOPED_TRACE(kind);
    fs::remove_all(model);
    make(model);
    // A regressed reader of /dev/zero ends in std::bad_alloc: the address space is capped at its
    // current size + 2 GiB meanwhile.
    rlimit old_cap{};
    ::getrlimit(RLIMIT_AS, &old_cap);
    long pages = 0;
    if (FILE* f = std::fopen("/proc/self/statm", "r")) {
      if (std::fscanf(f, "%ld", &pages) != 1) pages = 0;
      std::fclose(f);
    }
    rlimit cap = old_cap;
    cap.rlim_cur = static_cast<rlim_t>(pages) * static_cast<rlim_t>(::sysconf(_SC_PAGESIZE)) + (rlim_t{2} << 30);
    if (old_cap.rlim_cur == RLIM_INFINITY || cap.rlim_cur < old_cap.rlim_cur) ::setrlimit(RLIMIT_AS, &cap);
    auto result = std::async(std::launch::async, [&]() -> std::string {
      try {
        il::load_policy(d.path / "ckpt", registry());
        return "(accepted)";
      } catch (const std::exception& e) {
        return e.what();
      }
    });
    if (result.wait_for(std::chrono::seconds(20)) != std::future_status::ready) {
      ADD_FAILURE() << model << ": the load blocked";
      while (result.wait_for(std::chrono::milliseconds(100)) != std::future_status::ready) {
        const int fd = ::open(model.c_str(), O_WRONLY | O_NONBLOCK);
        if (fd >= 0) ::close(fd);
      }
    }
    const std::string m = result.get();
    ::setrlimit(RLIMIT_AS, &old_cap);
    EXPECT_NE(m.find(model.string()), std::string::npos) << m;
    EXPECT_NE(m.find("it is " + kind), std::string::npos) << m;
  }
}
