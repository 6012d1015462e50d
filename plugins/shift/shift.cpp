// shift: the distribution-shift diagnostic as a stage (the same function DAgger runs after each
// round, imitation.h): a learner's imitation loss (MSE to the expert's action, in env action
// space) on held-out expert states, and on the states the learner visits when it drives alone,
// each labelled by the expert. The gap between the two is the shift that DAgger targets.
// Held-out expert states: the last ceil(val_fraction * E) episodes of the dataset (the split
// `bc` and `dagger` hold out with the same val_fraction), or all of it with val_fraction 1.
// Output: shift (shift.json).
#include <spdlog/spdlog.h>
#include <chrono>

#include <cmath>

#include "il/files.h"
#include "il/imitation.h"

namespace {

namespace im = il::imitation;
using nlohmann::json;

json num(double v) { return std::isnan(v) ? json(nullptr) : json(v); }

// The options, each declared once (il::declare_fields): name, default, doc and range together.
struct ShiftArgs {
  double val_fraction = 0.1;
  int64_t parallel_envs = 8;
  int64_t torch_threads = 0;
  template <class F>
  void fields(F& f) {
    f("val_fraction", val_fraction, "Held-out episodes: the last ceil(f * E), as bc/dagger hold out (1: all)")
        .range(0, 1);
    f("parallel_envs", parallel_envs, "Environment copies stepped together").range(1, 1024);
    f("torch_threads", torch_threads, "libtorch intra-op threads (0: the run's threads)").range(0, 1024);
  }
};

class Shift final : public il::Algorithm {
 public:
  void run(il::StageContext& ctx) override {
    const auto& p = ctx.params();
    const auto a = il::read_fields<ShiftArgs>(p);
    il::nn::configure_torch(im::torch_threads(ctx));
    il::EnvFactory envs = ctx.env_factory();
    auto expert = ctx.policy_or_checkpoint("expert", "expert_checkpoint", envs);
    auto learner = ctx.load_policy(ctx.input_path("checkpoint"));
    auto* net = dynamic_cast<il::nn::ActionRegressor*>(learner.get());
    if (!net)
      throw il::Error(ctx.name() + ": learner '" + learner->component().plugin + "' is not an action regressor");
    const std::string part = learner->observation_part();
    const auto tl = std::chrono::steady_clock::now();
    il::Dataset ds = il::Dataset::load(ctx.input_path("dataset"), {part});
    const double load_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - tl).count();
    const double frac = a.val_fraction;
    std::vector<int64_t> rows =
        frac >= 1.0 ? im::rows_of(ds.episode_rows()) : im::split_by_episode(ds.episode_rows(), frac).val;
    im::MixtureOptions o;
    o.parallel_envs = static_cast<int>(a.parallel_envs);
    o.threads = ctx.threads();
    o.seed = il::mix_seed(ctx.seed(), "shift");
    auto t0 = std::chrono::steady_clock::now();
    auto r = im::shift_diagnostic(*net, *expert, envs, im::obs_tensor(ds.transitions(), part),
                                  im::label_tensor(ds.transitions()), rows, p.get_seeds("seeds"), o);
    const double shift_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    json j = {{"expert_states_loss", num(r.expert_states_loss)},
              {"learner_states_loss", num(r.learner_states_loss)},
              {"gap", num(r.learner_states_loss - r.expert_states_loss)},
              {"ratio", num(r.learner_states_loss / r.expert_states_loss)},
              {"expert_states", r.expert_states},
              {"learner_states", r.learner_states},
              {"learner_episodes", r.learner_episodes},
              {"learner_mean_reward", r.learner_mean_reward}};
    il::write_file_atomic(ctx.output_path("shift", "shift.json"), j.dump(2) + "\n");
    ctx.log_metrics(0, im::shift_metrics(r));
    for (const auto& [k, v] : j.items()) ctx.summary()[k] = v;
    ctx.summary()["time_split"] = {{"loading", load_s}, {"diagnostics", shift_s}};  // docs/plugins.md
    ctx.log().info(
        "{}: imitation loss on held-out expert states {:.5f} ({} states), on the learner's own states {:.5f} ({} "
        "states)",
        ctx.name(), r.expert_states_loss, r.expert_states, r.learner_states_loss, r.learner_states);
  }
};

void describe(il::Schema& s) {
  s.add_component("env", il::PluginKind::Env, "Environment (default: the experiment's env)");
  s.add_artifact("checkpoint", "The learner: a saved action-regressor policy ('@bc/policy')");
  s.add_artifact("dataset", "Expert demonstrations holding the held-out expert states ('@demos/dataset')");
  il::declare_fields<ShiftArgs>(s);
  s.add_component("expert", il::PluginKind::Policy, "The expert labelling the learner's states, as a policy plugin")
      .optional();
  s.add_artifact("expert_checkpoint", "The expert as a saved policy").optional();
  s.add_seeds("seeds", "3000000:3000004", "Episodes the learner drives alone (disjoint from evaluation seeds)");
}

void validate(const il::Params& p) { il::require_one_of(p, "expert", "expert_checkpoint"); }

il::PluginObject* create(const il::Params&, const il::CreateContext&) { return new Shift(); }
const char* const kOutputs[] = {"shift", nullptr};

}  // namespace

IL_PLUGIN_V(il::PluginKind::Algorithm,
            "Distribution-shift diagnostic: imitation loss on expert vs learner-visited states", nullptr, describe,
            create, kOutputs, validate)
