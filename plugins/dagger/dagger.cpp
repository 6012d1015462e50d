// dagger: Dataset Aggregation (Ross, Gordon & Bagnell 2011), as a thin loop over behaviour
// cloning (like imitation's SimpleDAggerTrainer):
//   0. the learner: BC on the expert dataset (bc_epochs, bc_learning_rate), or a warm start from
//      a saved BC policy (`checkpoint`);
//   1. for round i = 1..R: roll out the mixture for `episodes_per_round` episodes (the expert's
//      action with probability beta_i, drawn per STEP and env copy from a seeded generator; the
//      learner's otherwise), label EVERY visited state with the expert's action, aggregate, and
//      retrain on everything (epochs, learning_rate; warm_start keeps the weights, otherwise a
//      fresh `policy` is trained from scratch); evaluate with the evaluator on `eval_seeds` and run
//      the distribution-shift diagnostic (imitation.h) on `shift_seeds`. `lr_decay` lowers the
//      learning rate round by round; with `select_seeds` (validation tracks) the learner is scored
//      after each round and the best round's weights become the policy (model selection on tracks
//      that no evaluation uses, never on the held-out test seeds).
// The expert (a policy plugin or a checkpoint) may read another observation part than the
// learner: a privileged `state` expert labels a `pixels` learner. Validation (and the expert-state
// half of the shift diagnostic) uses the held-out demo episodes (the last ceil(val_fraction * E),
// as in `bc` and `shift`); every DAgger-collected state is training data.
//
// beta schedules (imitation.h, beta_for_round): `constant` beta (beta = 0, the learner always
// drives, is the tutorial's choice), `linear` beta * (1 - (i - 1) / R), `exponential` beta_p^i.
//
// With `average_from` the policy is instead the mean of the weights of the rounds from that one
// on (weight averaging over the warm-started rounds; the network has no batch statistics to redo).
// Outputs: policy (the last round's learner, the selected round's, or the average), curve (curve.json: one record per
// round with beta, labels, train/val loss, evaluation, shift), dataset (only with save_dataset: the DAgger-collected
// episodes, a Minari dataset folder `dagger_dataset/` whose `actions` are the executed actions and infos/expert_actions
// the expert's labels; with `minari: false` the single file dagger_dataset.h5 with labels in `actions` and
// `actions_taken`; the aggregate is the demos plus these episodes), rounds (only with save_rounds: rounds/round_<i>,
// each round's learner as a policy checkpoint).
#include <spdlog/spdlog.h>

#include <chrono>
#include <cmath>
#include <limits>

#include "il/checkpoint.h"
#include "il/files.h"
#include "il/imitation.h"
#include "il/rollout.h"
#include "il/stage.h"

namespace {

namespace im = il::imitation;
using nlohmann::json;

std::vector<std::string> unique(std::vector<std::string> v) {
  std::vector<std::string> out;
  for (auto& s : v)
    if (std::find(out.begin(), out.end(), s) == out.end()) out.push_back(s);
  return out;
}

json num(double v) { return std::isnan(v) ? json(nullptr) : json(v); }

// The options, each declared once (il::declare_fields): name, default, doc and range together.
struct DaggerArgs {
  int64_t demo_episodes = 0;
  int64_t rounds = 5;
  int64_t episodes_per_round = 10;
  std::string beta_schedule = "constant";
  double beta = 0.0;
  double beta_p = 0.5;
  int64_t epochs = 5;
  double learning_rate = 1e-4;
  double lr_decay = 1.0;
  bool warm_start = true;
  int64_t bc_epochs = 20;
  double bc_learning_rate = 3e-4;
  int64_t batch_size = 64;
  double val_fraction = 0.1;
  int64_t patience = 0;
  bool keep_best = false;
  bool validate_every_epoch = false;
  std::string evaluator = "evaluator";
  int64_t eval_parallel_envs = 8;
  bool evaluate_initial = true;
  bool shift = true;
  int64_t parallel_envs = 8;
  bool save_dataset = false;
  bool minari = true;
  std::string dataset_id;
  int64_t reserve_episode_steps = 1000;
  int64_t torch_threads = 0;
  bool save_rounds = false;
  int64_t average_from = 0;
  template <class F>
  void fields(F& f) {
    f("demo_episodes", demo_episodes, "Use only the first N demo episodes (0: all); for label-budget studies")
        .range(0, 1 << 30);
    f("rounds", rounds, "DAgger rounds R").range(0, 10000);
    f("episodes_per_round", episodes_per_round, "Mixture-policy episodes per round").range(1, 1 << 20);
    f("beta_schedule", beta_schedule, "beta_i schedule").choices({"constant", "linear", "exponential"});
    f("beta", beta, "beta0: constant value, or the linear schedule's round-1 value").range(0, 1);
    f("beta_p", beta_p, "Exponential schedule: beta_i = beta_p^i").range(0, 1);
    f("epochs", epochs, "Epochs of retraining per round (over the whole aggregate)").range(0, 100000);
    f("learning_rate", learning_rate, "Adam learning rate of the per-round retraining").range(0, 10);
    f("lr_decay", lr_decay, "Round i retrains with learning_rate * lr_decay^(i-1) (1: the same in every round)")
        .range(0, 1);
    f("warm_start", warm_start,
      "Keep the learner's weights between rounds (false: retrain a fresh `policy`, or a fresh copy of the "
      "`checkpoint`'s plugin)");
    f("bc_epochs", bc_epochs, "Initial BC epochs (without 'checkpoint')").range(0, 100000);
    f("bc_learning_rate", bc_learning_rate, "Initial BC learning rate").range(0, 10);
    f("batch_size", batch_size, "Minibatch size").range(1, 1 << 20);
    f("val_fraction", val_fraction, "Demo episodes held out (the last ones): validation and the shift diagnostic")
        .range(0, 0.9);
    f("patience", patience, "Early stopping within a round's training (0: off)").range(0, 100000);
    f("keep_best", keep_best, "End each round's training with its best-validation weights");
    f("validate_every_epoch", validate_every_epoch,
      "Validate after every epoch of a round (false: after its last epoch only, the loss the round reports; "
      "keep_best and patience validate every epoch anyway)");
    f("evaluator", evaluator, "Evaluator plugin scoring the learner after each round (deterministic actions)");
    f("eval_parallel_envs", eval_parallel_envs, "The evaluator's parallel_envs").range(1, 1024);
    f("evaluate_initial", evaluate_initial, "Evaluate and diagnose the initial learner too (round 0)");
    f("shift", shift, "Run the distribution-shift diagnostic after each round");
    f("parallel_envs", parallel_envs, "Environment copies stepped together").range(1, 1024);
    f("save_dataset", save_dataset, "Write the DAgger-collected episodes as a dataset (output 'dataset')");
    f("minari", minari,
      "save_dataset writes a Minari dataset folder (dagger_dataset/, expert labels in infos/expert_actions); "
      "false: the single file dagger_dataset.h5 of earlier versions");
    f("dataset_id", dataset_id, "Minari dataset id of the saved dataset (default: <env plugin>/<stage>-v0)");
    f("reserve_episode_steps", reserve_episode_steps,
      "Memory reserved per round episode (steps), to avoid re-copying the aggregate")
        .range(0, 1 << 20);
    f("torch_threads", torch_threads, "libtorch intra-op threads (0: the run's threads)").range(0, 1024);
    f("save_rounds", save_rounds,
      "Also save every round's learner (output 'rounds': rounds/round_<i>, a policy checkpoint each), e.g. to "
      "evaluate the rounds afterwards");
    f("average_from", average_from,
      "The policy is the mean of the weights of rounds average_from..R (weight averaging over rounds, as in "
      "stochastic weight averaging; 0: off, the last round's or the selected round's weights)")
        .range(0, 10000);
  }
};

class Dagger final : public il::Algorithm {
 public:
  void run(il::StageContext& ctx) override {
    const auto& p = ctx.params();
    const auto a = il::read_fields<DaggerArgs>(p);
    il::nn::configure_torch(im::torch_threads(ctx));
    il::EnvFactory envs = ctx.env_factory();
    const auto& space = envs.observation_space();
    const auto& aspace = envs.action_space();
    auto expert = ctx.policy_or_checkpoint("expert", "expert_checkpoint", envs);

    std::shared_ptr<il::Policy> learner;
    const bool warm = p.has("checkpoint");
    learner = warm ? ctx.load_policy(ctx.input_path("checkpoint")) : ctx.make_policy("policy", space, aspace);
    // warm_start false: each round retrains a fresh `policy`, or (with a `checkpoint`, which
    // replaces `policy`) a fresh object of the checkpoint's plugin and parameters.
    const il::ComponentSpec learner_component = learner->component();
    auto fresh_learner = [&](int64_t round) -> std::shared_ptr<il::Policy> {
      if (p.has("policy")) return ctx.make_policy("policy", space, aspace);
      const il::CreateContext c{&space, &aspace, il::mix_seed(ctx.seed(), "policy/fresh/" + std::to_string(round))};
      return ctx.plugins().create_as<il::Policy>(learner_component, c);
    };
    auto* net = as_regressor(ctx, learner);
    learner->seed(il::mix_seed(ctx.seed(), "init"));
    const std::string part = learner->observation_part();

    const int64_t rounds = a.rounds, per_round = a.episodes_per_round;
    auto seeds = p.get_seeds("seeds");
    if (static_cast<int64_t>(seeds.size()) < rounds * per_round)
      throw il::Error(ctx.name() + ": 'seeds' holds " + std::to_string(seeds.size()) + " seeds, " +
                      std::to_string(rounds * per_round) + " needed (rounds x episodes_per_round)");
    const auto eval_seeds = p.get_seeds("eval_seeds");
    const auto shift_seeds = p.get_seeds("shift_seeds");
    const auto select_seeds = p.has("select_seeds") ? p.get_seeds("select_seeds") : std::vector<int64_t>{};
    const auto schedule = im::parse_beta_schedule(a.beta_schedule);

    // The aggregate: demos (if any) first, then each round's episodes.
    il::Transitions agg(space, {part}, aspace.dim());
    std::vector<int64_t> train_rows, val_rows;
    int64_t demo_transitions = 0;
    double load_s = 0;
    if (p.has("dataset")) {
      const auto tl = std::chrono::steady_clock::now();
      il::Dataset demos = il::Dataset::load(ctx.input_path("dataset"), {part});
      auto split = im::split_by_episode(im::first_episodes(demos.episode_rows(), a.demo_episodes), a.val_fraction);
      agg.reserve(demos.transitions().size() + rounds * per_round * a.reserve_episode_steps);
      agg.append(demos.transitions());
      load_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - tl).count();
      train_rows = split.train, val_rows = split.val;
      demo_transitions = static_cast<int64_t>(split.train.size() + split.val.size());
      ctx.log().info("{}: demos {} transitions for training ({} episodes), {} held out ({} episodes)", ctx.name(),
                     split.train.size(), split.train_episodes, split.val.size(), split.val_episodes);
    }
    // The same evaluator plugin as the evaluation stages (built here: as a nested component its
    // stage-level rule "policy or checkpoint" would not hold).
    il::ComponentSpec ev;
    ev.plugin = a.evaluator;
    ev.kind = il::PluginKind::Evaluator;
    ev.key_path = ctx.name() + ".evaluator";
    ev.params.set("parallel_envs", a.eval_parallel_envs);
    ev.params.set("deterministic", true);
    auto evaluator = ctx.plugins().create_as<il::Evaluator>(ev);

    im::MixtureOptions mix;
    mix.parallel_envs = static_cast<int>(a.parallel_envs);
    mix.threads = ctx.threads();
    mix.store_parts = {part};

    std::unique_ptr<il::DatasetWriter> writer;
    std::vector<std::string> writer_parts;
    if (a.save_dataset) {
      writer_parts = unique({part, expert->observation_part()});
      il::DatasetMeta meta;
      meta.env = il::component_to_yaml(p.get_component("env"));
      meta.source = "dagger labels by expert:\n" + il::component_to_yaml(expert->component());
      std::vector<int64_t> used(seeds.begin(), seeds.begin() + rounds * per_round);
      meta.seeds = used;
      meta.algorithm = "dagger";
      meta.layout = a.minari ? il::DatasetLayout::Minari : il::DatasetLayout::SingleFile;
      meta.dataset_id = il::default_dataset_id(a.dataset_id, p.get_component("env").plugin, ctx.name());
      const bool minari = meta.layout == il::DatasetLayout::Minari;
      writer = std::make_unique<il::DatasetWriter>(
          ctx.output_path("dataset", minari ? "dagger_dataset" : "dagger_dataset.h5"), space, aspace, meta,
          writer_parts, true);
    }

    json curve = json::array();
    // Where the stage's time goes (summary time_split, docs/plugins.md; bin/peak_bench adds it up).
    using Clock = std::chrono::steady_clock;
    auto since = [](Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); };
    double train_s = 0, val_s = 0, rollout_s = 0, eval_s = 0, shift_s = 0;
    // Round selection (select_seeds): the best validation score so far and that round's weights.
    double best_score = -std::numeric_limits<double>::infinity();
    int64_t best_round = -1;
    std::vector<torch::Tensor> best_weights;
    // Weight averaging (average_from): the running sum of rounds average_from..R.
    im::WeightAverage average;
    int64_t train_samples = 0;
    auto train = [&](int64_t epochs, double lr, int64_t round) {
      im::TrainOptions o;
      o.epochs = epochs;
      o.batch_size = a.batch_size;
      o.lr = lr;
      o.patience = a.patience;
      o.keep_best = a.keep_best;
      o.validate_every_epoch = a.validate_every_epoch;
      o.seed = il::mix_seed(ctx.seed(), "shuffle/" + std::to_string(round));
      auto obs = im::obs_tensor(agg, part);
      auto labels = im::label_tensor(agg);
      auto res = im::train_regressor(*net, obs, labels, train_rows, val_rows, o, [&](const im::EpochStats& e) {
        if (std::isnan(e.val_loss))
          ctx.log().info("{}: round {} epoch {}/{} train loss {:.5f} ({:.0f} samples/s)", ctx.name(), round, e.epoch,
                         epochs, e.train_loss, e.samples_per_s);
        else
          ctx.log().info("{}: round {} epoch {}/{} train loss {:.5f} val loss {:.5f} ({:.0f} samples/s)", ctx.name(),
                         round, e.epoch, epochs, e.train_loss, e.val_loss, e.samples_per_s);
      });
      train_s += res.train_seconds;
      val_s += res.val_seconds;
      train_samples += res.samples;
      return res;
    };
    // Evaluation + shift diagnostic + metrics for the learner after round `round`.
    auto report = [&](int64_t round, double beta, const im::TrainResult* tr, const im::LabelledRollout* roll) {
      json rec = {{"round", round}, {"beta", beta}, {"labels", agg.size()}, {"train_transitions", train_rows.size()}};
      il::MetricList m = {{"dagger/round", static_cast<double>(round)},
                          {"dagger/beta", beta},
                          {"dagger/labels", static_cast<double>(agg.size())}};
      if (roll) {
        double r = 0;
        for (const auto& e : roll->episodes) r += e.reward;
        r /= std::max<double>(1, static_cast<double>(roll->episodes.size()));
        double frac = roll->steps ? static_cast<double>(roll->expert_steps) / static_cast<double>(roll->steps) : 0;
        m.insert(m.end(), {{"dagger/new_labels", static_cast<double>(roll->data.size())},
                           {"dagger/expert_step_fraction", frac},
                           {"rollout/ep_rew_mean", r}});
        rec["new_labels"] = roll->data.size();
        rec["expert_step_fraction"] = frac;
        rec["rollout_mean_reward"] = r;
      }
      if (tr && !tr->epochs.empty()) {
        m.emplace_back("train/loss", tr->epochs.back().train_loss);
        m.emplace_back("time/samples_per_s", tr->samples_per_s);
        rec["train_loss"] = tr->epochs.back().train_loss;
        rec["samples_per_s"] = tr->samples_per_s;
        if (!std::isnan(tr->epochs.back().val_loss)) {
          m.emplace_back("val/loss", tr->epochs.back().val_loss);
          rec["val_loss"] = tr->epochs.back().val_loss;
        }
      }
      if (!eval_seeds.empty()) {
        auto t0 = Clock::now();
        auto r = evaluator->evaluate(*learner, envs, eval_seeds, &ctx);
        eval_s += since(t0);
        json j = il::eval_result_to_json(r);
        j.erase("per_episode");
        rec["eval"] = j;
        m.insert(m.end(), {{"eval/mean_reward", r.mean_reward},
                           {"eval/std_reward", r.std_reward},
                           {"eval/ci95_low", r.ci95_low},
                           {"eval/ci95_high", r.ci95_high}});
        for (const auto& em : j["episode_metrics"])  // the env's declared metrics, e.g. eval/lap_finished
          if (em.contains("mean") && em["mean"].is_number())
            m.emplace_back("eval/" + em["key"].get<std::string>(), em["mean"].get<double>());
        ctx.log().info("{}: round {} eval mean reward {:.1f} +/- {:.1f} (95% CI [{:.1f}, {:.1f}]) in {:.0f} s",
                       ctx.name(), round, r.mean_reward, r.std_reward, r.ci95_low, r.ci95_high, since(t0));
      }
      if (a.shift) {
        auto t0 = Clock::now();
        im::MixtureOptions o = mix;
        o.seed = il::mix_seed(ctx.seed(), "shift/" + std::to_string(round));
        // The round's last validation pass gave the expert-state loss of these weights already.
        auto s = tr && !std::isnan(tr->final_val_action_mse)
                     ? im::shift_diagnostic(*net, *expert, envs, tr->final_val_action_mse,
                                            static_cast<int64_t>(val_rows.size()), shift_seeds, o)
                     : im::shift_diagnostic(*net, *expert, envs, im::obs_tensor(agg, part), im::label_tensor(agg),
                                            val_rows, shift_seeds, o);
        shift_s += since(t0);
        auto sm = im::shift_metrics(s);
        m.insert(m.end(), sm.begin(), sm.end());
        rec["shift"] = {{"expert_states_loss", num(s.expert_states_loss)},
                        {"learner_states_loss", num(s.learner_states_loss)},
                        {"expert_states", s.expert_states},
                        {"learner_states", s.learner_states},
                        {"learner_mean_reward", s.learner_mean_reward}};
        ctx.log().info("{}: round {} imitation loss on expert states {:.5f}, on the learner's own states {:.5f}",
                       ctx.name(), round, s.expert_states_loss, s.learner_states_loss);
      }
      if (!select_seeds.empty()) {
        auto t0 = Clock::now();
        auto r = evaluator->evaluate(*learner, envs, select_seeds, &ctx);
        eval_s += since(t0);
        rec["select_mean_reward"] = r.mean_reward;
        m.emplace_back("dagger/select_mean_reward", r.mean_reward);
        if (r.mean_reward > best_score) {
          best_score = r.mean_reward, best_round = round;
          best_weights = im::snapshot(net->module());
        }
        ctx.log().info("{}: round {} validation mean reward {:.1f} over {} tracks (best: round {})", ctx.name(), round,
                       r.mean_reward, select_seeds.size(), best_round);
      }
      ctx.log_metrics(round, m);
      curve.push_back(rec);
    };

    // Round 0: the initial learner.
    im::TrainResult bc_result;
    if (!warm) {
      if (train_rows.empty())
        throw il::Error(ctx.name() + ": without a 'checkpoint', a 'dataset' of demonstrations is needed");
      bc_result = train(a.bc_epochs, a.bc_learning_rate, 0);
    }
    if (a.evaluate_initial && !il::StageContext::stop_requested()) report(0, 1.0, warm ? nullptr : &bc_result, nullptr);

    for (int64_t i = 1; i <= rounds && !il::StageContext::stop_requested(); ++i) {
      const double beta = im::beta_for_round(schedule, i, rounds, a.beta, a.beta_p);
      std::vector<int64_t> round_seeds(seeds.begin() + (i - 1) * per_round, seeds.begin() + i * per_round);
      im::MixtureOptions o = mix;
      o.beta = beta;
      o.seed = il::mix_seed(ctx.seed(), "mixture/" + std::to_string(i));
      o.writer = writer.get();
      o.writer_parts = writer_parts;
      auto t0 = Clock::now();
      auto roll = im::rollout_labelled(*learner, *expert, envs, round_seeds, o);
      rollout_s += since(t0);
      if (il::StageContext::stop_requested()) break;
      const int64_t begin = agg.size();
      agg.append(roll.data);
      for (int64_t r = begin; r < agg.size(); ++r) train_rows.push_back(r);
      ctx.log().info(
          "{}: round {} beta {:.3f}: {} new labelled states ({:.0f} % expert-driven) in {:.0f} s, {} in total",
          ctx.name(), i, beta, roll.data.size(),
          100.0 * static_cast<double>(roll.expert_steps) / std::max<int64_t>(1, roll.steps), since(t0), agg.size());
      if (!a.warm_start) {
        learner = fresh_learner(i);
        net = as_regressor(ctx, learner);
        learner->seed(il::mix_seed(ctx.seed(), "init/" + std::to_string(i)));
      }
      auto tr = train(a.epochs, a.learning_rate * std::pow(a.lr_decay, static_cast<double>(i - 1)), i);
      if (il::StageContext::stop_requested()) break;  // a part-trained round is not evaluated
      report(i, beta, &tr, &roll);
      if (a.save_rounds)
        il::save_policy(*learner, ctx.output_path("rounds") / ("round_" + std::to_string(i)), space, aspace);
      if (a.average_from > 0 && i >= a.average_from) average.add(net->module());
    }
    if (il::StageContext::stop_requested()) {  // no outputs from a part run: resume re-runs dagger
      ctx.log().info("{}: stopped; resume runs the stage again", ctx.name());
      return;
    }
    if (writer) writer->commit();
    const int64_t last_round = curve.empty() ? -1 : curve.back()["round"].get<int64_t>();
    if (best_round >= 0 && best_round != last_round) {
      im::restore(net->module(), best_weights);
      ctx.log().info("{}: the policy is round {}'s (validation mean reward {:.1f}), not the last round's", ctx.name(),
                     best_round, best_score);
    }
    json average_eval;
    if (average.count() > 0) {
      average.assign_to(net->module());
      ctx.log().info("{}: the policy is the mean of the weights of rounds {}..{}", ctx.name(), a.average_from,
                     last_round);
      if (!eval_seeds.empty()) {  // the averaged weights were never evaluated in a round
        auto t0 = Clock::now();
        auto r = evaluator->evaluate(*learner, envs, eval_seeds, &ctx);
        eval_s += since(t0);
        average_eval = il::eval_result_to_json(r);
        average_eval.erase("per_episode");
        ctx.log().info("{}: averaged weights: eval mean reward {:.1f} +/- {:.1f}", ctx.name(), r.mean_reward,
                       r.std_reward);
      }
    }
    il::save_policy(*learner, ctx.output_path("policy"), space, aspace);
    il::write_file_atomic(ctx.output_path("curve", "curve.json"), curve.dump(2) + "\n");

    auto& s = ctx.summary();
    s["rounds"] = curve;
    s["labels"] = agg.size();
    s["demo_transitions"] = demo_transitions;
    s["dagger_transitions"] = agg.size() - demo_transitions;
    if (best_round >= 0) {
      s["selected_round"] = best_round;
      s["selected_validation_reward"] = best_score;
    }
    // The evaluation of the weights that are the output.
    if (average.count() > 0) {
      s["averaged_rounds"] = {a.average_from, last_round};
      if (!average_eval.is_null()) s["final_eval"] = average_eval;
    } else {
      for (const auto& rec : curve)
        if (rec["round"].get<int64_t>() == (best_round >= 0 ? best_round : last_round) && rec.contains("eval"))
          s["final_eval"] = rec["eval"];
    }
    s["training_samples"] = train_samples;
    if (train_s > 0) s["samples_per_s"] = static_cast<double>(train_samples) / train_s;
    s["time_split"] = {{"loading", load_s},     {"training", train_s},  {"validation", val_s},
                       {"rollouts", rollout_s}, {"evaluation", eval_s}, {"diagnostics", shift_s}};
  }

 private:
  static il::nn::ActionRegressor* as_regressor(il::StageContext& ctx, const std::shared_ptr<il::Policy>& p) {
    auto* net = dynamic_cast<il::nn::ActionRegressor*>(p.get());
    if (!net)
      throw il::Error(ctx.name() + ": learner '" + p->component().plugin +
                      "' is not an action regressor (e.g. cnn or mlp)");
    return net;
  }
};

void describe(il::Schema& s) {
  s.add_component("env", il::PluginKind::Env, "Environment (default: the experiment's env)");
  s.add_artifact("dataset", "Expert demonstrations ('@collect_stage/dataset'); aggregated with the DAgger data")
      .optional();
  s.add_component("policy", il::PluginKind::Policy,
                  "The learner (an action regressor), trained from scratch by BC first")
      .default_plugin("cnn")
      .unless_given("checkpoint");
  s.add_artifact("checkpoint", "Warm start: a saved learner (e.g. '@bc/policy') instead of the initial BC").optional();
  s.add_component("expert", il::PluginKind::Policy, "The expert labelling every state, as a policy plugin").optional();
  s.add_artifact("expert_checkpoint", "The expert as a saved policy ('@stage/policy' or a path)").optional();
  s.add_seeds("seeds", "2000000:2001000", "Rollout seeds; round i uses the i-th block of episodes_per_round");
  s.add_seeds("eval_seeds", "1000000:1000050", "Evaluation seeds per round (empty list: no evaluation)");
  s.add_seeds("shift_seeds", "3000000:3000004", "Learner-driven episodes of the shift diagnostic");
  s.add_seeds("select_seeds", "",
              "Validation tracks (keep them disjoint from every evaluation's seeds): the learner is scored on "
              "them after each round and the best round's weights are the stage's policy (unset: the last round's)")
      .optional();
  il::declare_fields<DaggerArgs>(s);
}

void validate(const il::Params& p) {
  il::require_one_of(p, "expert", "expert_checkpoint");
  if (!p.has("dataset") && !p.has("checkpoint"))
    throw il::Error("give 'dataset' (demonstrations for the initial BC) and/or 'checkpoint' (a BC warm start)");
  const auto a = il::read_fields<DaggerArgs>(p);
  if (!a.dataset_id.empty()) il::check_dataset_id(a.dataset_id);
  if (a.average_from > a.rounds)
    throw il::Error("average_from: " + std::to_string(a.average_from) +
                    " is after the last round (rounds: " + std::to_string(a.rounds) + ")");
  if (a.average_from > 0 && p.has("select_seeds") && !p.get_seeds("select_seeds").empty())
    throw il::Error("average_from and select_seeds: give one way to choose the policy's weights, not both");
  // Round i rolls out the i-th block of episodes_per_round seeds: too few is a spec error, before
  // BC has trained for minutes.
  if (const auto n = static_cast<int64_t>(p.get_seeds("seeds").size()); n < a.rounds * a.episodes_per_round)
    throw il::Error("seeds: holds " + std::to_string(n) + " seeds, rounds x episodes_per_round = " +
                    std::to_string(a.rounds * a.episodes_per_round) + " needed");
}

il::PluginObject* create(const il::Params&, const il::CreateContext&) { return new Dagger(); }
const char* const kOutputs[] = {"policy", "curve", "dataset", "rounds", nullptr};

}  // namespace

IL_PLUGIN_V(il::PluginKind::Algorithm,
            "DAgger: expert-labelled mixture rollouts aggregated round by round, BC retraining", nullptr, describe,
            create, kOutputs, validate)
