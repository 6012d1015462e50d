// bc: behaviour cloning. Supervised regression of an ActionRegressor policy (default `cnn`) on an
// expert dataset (an HDF5 artifact from `collect`): MSE between forward(obs) and
// to_network(expert action), Adam, minibatches from a seeded permutation per epoch. Validation is
// held out by episode (the last ceil(val_fraction * E) episodes, see imitation.h), its loss is
// logged per epoch, and with `patience` training stops early; `keep_best` ends with the best
// validation epoch's weights. The whole dataset part is one in-memory tensor [N, ...] and
// batches are index_select'ed from it, so the pipeline costs (almost) nothing over the raw
// libtorch loop; `bench_batches` > 0 measures both before training (summary: bench).
//
// Metrics per epoch (step = epoch): train/loss, val/loss, time/samples_per_s, time/epoch_s.
// Summary: the split, the training samples/s, and time_split (loading, benchmark, training,
// validation seconds).
#include <spdlog/spdlog.h>

#include <chrono>
#include <cmath>

#include "il/checkpoint.h"
#include "il/imitation.h"
#include "il/progress.h"

namespace {

namespace im = il::imitation;

// The parts to load for a learner: its `observation` parameter when it has one, else all.
std::vector<std::string> learner_parts(const il::ComponentSpec& policy) {
  if (policy.params.has("observation")) return {policy.params.get_string("observation")};
  return {};
}

// The options, each declared once (il::declare_fields): name, default, doc and range together.
struct BcArgs {
  int64_t epochs = 20;
  int64_t batch_size = 64;
  double learning_rate = 3e-4;
  double val_fraction = 0.1;
  int64_t patience = 0;
  bool keep_best = true;
  int64_t episodes = 0;
  int64_t torch_threads = 0;
  int64_t bench_batches = 0;
  template <class F>
  void fields(F& f) {
    f("epochs", epochs, "Passes over the training split").range(0, 100000);
    f("batch_size", batch_size, "Minibatch size").range(1, 1 << 20);
    f("learning_rate", learning_rate, "Adam learning rate").range(0, 10);
    f("val_fraction", val_fraction, "Fraction of the episodes held out for validation (the last ones)").range(0, 0.9);
    f("patience", patience, "Early stopping: stop after this many epochs without a better val loss (0: off)")
        .range(0, 100000);
    f("keep_best", keep_best, "End with the weights of the best validation epoch (when there is a validation split)");
    f("episodes", episodes, "Use only the first N episodes of the dataset (0: all); for label-budget studies")
        .range(0, 1 << 30);
    f("torch_threads", torch_threads, "libtorch intra-op threads (0: the run's threads)").range(0, 1024);
    f("bench_batches", bench_batches,
      "Before training, time this many batches of the raw loop vs the pipeline (0: off)")
        .range(0, 1 << 20);
  }
};

class Bc final : public il::Algorithm {
 public:
  void run(il::StageContext& ctx) override {
    const auto& p = ctx.params();
    const auto a = il::read_fields<BcArgs>(p);
    il::nn::configure_torch(im::torch_threads(ctx));
    auto t0 = std::chrono::steady_clock::now();
    // A saved learner (`checkpoint`) replaces `policy`: it is loaded first, so the dataset part
    // read is the one it acts on.
    std::shared_ptr<il::Policy> policy;
    if (p.has("checkpoint")) policy = ctx.load_policy(ctx.input_path("checkpoint"));
    const auto path = ctx.input_path("dataset");
    il::Dataset ds = il::Dataset::load(
        path, policy ? std::vector<std::string>{policy->observation_part()} : learner_parts(p.get_component("policy")));
    const double load_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (!policy) policy = ctx.make_policy("policy", ds.observation_space(), ds.action_space());
    auto* net = dynamic_cast<il::nn::ActionRegressor*>(policy.get());
    if (!net)
      throw il::Error(ctx.name() + ": policy '" + policy->component().plugin +
                      "' is not an action regressor (behaviour cloning needs e.g. cnn or mlp)");
    policy->seed(il::mix_seed(ctx.seed(), "init"));
    const il::Transitions& t = ds.transitions();
    auto episodes = im::first_episodes(ds.episode_rows(), a.episodes);
    im::Split split = im::split_by_episode(episodes, a.val_fraction);
    auto obs = im::obs_tensor(t, policy->observation_part());
    auto labels = im::label_tensor(t);
    ctx.log().info("{}: {} transitions ({} episodes) for training, {} ({} episodes) held out; loaded in {:.1f} s",
                   ctx.name(), split.train.size(), split.train_episodes, split.val.size(), split.val_episodes, load_s);

    im::TrainOptions o;
    o.epochs = a.epochs;
    o.batch_size = a.batch_size;
    o.lr = a.learning_rate;
    o.patience = a.patience;
    o.keep_best = a.keep_best;
    o.seed = il::mix_seed(ctx.seed(), "shuffle");

    double bench_s = 0;
    if (a.bench_batches > 0) {
      auto tb = std::chrono::steady_clock::now();
      auto b = im::bench_throughput(*net, obs, labels, split.train, o.batch_size, a.bench_batches, o.lr,
                                    il::mix_seed(ctx.seed(), "bench"));
      ctx.summary()["bench"] = {{"raw_samples_per_s", b.raw},
                                {"pipeline_samples_per_s", b.pipeline},
                                {"pipeline_over_raw", b.pipeline / b.raw},
                                {"batches", b.batches},
                                {"batch_size", b.batch_size},
                                {"torch_threads", il::nn::configured_threads()}};
      ctx.log_metrics(0, {{"bench/raw_samples_per_s", b.raw}, {"bench/pipeline_samples_per_s", b.pipeline}});
      ctx.log().info("{}: throughput raw loop {:.0f} samples/s, data pipeline {:.0f} samples/s ({:.1f} %)", ctx.name(),
                     b.raw, b.pipeline, 100.0 * b.pipeline / b.raw);
      bench_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - tb).count();
    }

    il::Progress progress(ctx.name(), o.epochs, "epochs");
    auto res = im::train_regressor(*net, obs, labels, split.train, split.val, o, [&](const im::EpochStats& e) {
      il::MetricList m = {
          {"train/loss", e.train_loss}, {"time/samples_per_s", e.samples_per_s}, {"time/epoch_s", e.seconds}};
      if (!std::isnan(e.val_loss)) m.emplace_back("val/loss", e.val_loss);
      ctx.log_metrics(e.epoch, m);
      ctx.log().info("{}: epoch {}/{} train loss {:.5f} val loss {:.5f} ({:.0f} samples/s)", ctx.name(), e.epoch,
                     o.epochs, e.train_loss, e.val_loss, e.samples_per_s);
      progress.update(e.epoch);
    });
    progress.finish();
    if (il::StageContext::stop_requested()) {  // a part-trained policy is no output: resume re-runs bc
      ctx.log().info("{}: stopped; resume runs the stage again", ctx.name());
      return;
    }
    il::save_policy(*policy, ctx.output_path("policy"), ds.observation_space(), ds.action_space());

    auto& s = ctx.summary();
    s["train_transitions"] = split.train.size();
    s["val_transitions"] = split.val.size();
    s["train_episodes"] = split.train_episodes;
    s["val_episodes"] = split.val_episodes;
    s["epochs_run"] = res.epochs.size();
    s["stopped_early"] = res.stopped_early;
    s["samples_per_s"] = res.samples_per_s;
    s["training_samples"] = res.samples;
    // Where the stage's time went (docs/plugins.md, "time_split"; bin/peak_bench adds it up).
    s["time_split"] = {
        {"loading", load_s}, {"benchmark", bench_s}, {"training", res.train_seconds}, {"validation", res.val_seconds}};
    if (!res.epochs.empty()) s["final_train_loss"] = res.epochs.back().train_loss;
    if (res.best_epoch > 0) s["best_epoch"] = res.best_epoch, s["best_val_loss"] = res.best_val_loss;
  }
};

void describe(il::Schema& s) {
  s.add_artifact("dataset", "Expert demonstrations: '@collect_stage/dataset' or a path to a dataset .h5");
  s.add_component("policy", il::PluginKind::Policy, "The learner (an action regressor)")
      .default_plugin("cnn")
      .unless_given("checkpoint");
  s.add_artifact("checkpoint", "Start from this saved learner instead of a fresh `policy`").optional();
  il::declare_fields<BcArgs>(s);
}

il::PluginObject* create(const il::Params&, const il::CreateContext&) { return new Bc(); }
const char* const kOutputs[] = {"policy", nullptr};

}  // namespace

IL_PLUGIN(il::PluginKind::Algorithm, "Behaviour cloning: MSE regression of an action-regressor policy on a dataset",
          nullptr, describe, create, kOutputs)
