// collect: rolls a policy (usually the expert) out for N episodes and stores every transition
// in a dataset (il/dataset.h documents the layout): by default a Minari dataset folder
// `dataset/` (data/main_data.hdf5 + data/metadata.json), with `minari: false` the single file
// `dataset.h5` of earlier versions. Stores all observation parts by
// default, so a `state` expert's demonstrations can train a `pixels` learner. Also writes a
// strip of sample frames (samples.png) when the env has a `pixels` part.
#include <spdlog/spdlog.h>
#include <chrono>
#include <cstring>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "il/algorithm.h"
#include "il/dataset.h"
#include "il/progress.h"
#include "il/rollout.h"
#include "il/stage.h"

namespace {

// Up to `n` frames of the first episode, evenly spaced, side by side, scaled x2 (nearest).
void write_samples(const il::Transitions& t, int64_t rows, const std::filesystem::path& path, int n = 8) {
  const il::Box& b = t.space().at("pixels").box;
  if (b.shape.size() != 3 || b.shape[2] != 3 || b.dtype != il::DType::UInt8 || rows == 0) return;
  const int h = static_cast<int>(b.shape[0]), w = static_cast<int>(b.shape[1]);
  n = static_cast<int>(std::min<int64_t>(n, rows));
  cv::Mat strip(h, w * n, CV_8UC3);
  for (int k = 0; k < n; ++k) {
    int64_t row = n > 1 ? k * (rows - 1) / (n - 1) : 0;
    cv::Mat frame(h, w, CV_8UC3, const_cast<uint8_t*>(t.part("pixels") + row * static_cast<int64_t>(b.bytes())));
    cv::Mat bgr;
    cv::cvtColor(frame, bgr, cv::COLOR_RGB2BGR);
    bgr.copyTo(strip(cv::Rect(k * w, 0, w, h)));
  }
  cv::Mat big;
  cv::resize(strip, big, cv::Size(), 2, 2, cv::INTER_NEAREST);
  cv::imwrite(path.string(), big);
}

// The options, each declared once (il::declare_fields): name, default, doc and range together.
struct CollectArgs {
  std::vector<std::string> parts;
  bool deterministic = true;
  int64_t parallel_envs = 8;
  bool minari = true;
  std::string dataset_id;
  template <class F>
  void fields(F& f) {
    f("parts", parts, "Observation parts to store (empty: all)");
    f("deterministic", deterministic, "Demonstrator acts with its mean/greedy action");
    f("parallel_envs", parallel_envs, "Environment copies stepped together").range(1, 1024);
    f("minari", minari,
      "Write a Minari dataset folder (dataset/data/main_data.hdf5 + metadata.json); false: the single file "
      "dataset.h5 of earlier versions");
    f("dataset_id", dataset_id, "Minari dataset id in metadata.json (default: <env plugin>/<stage>-v0)");
  }
};

class Collect final : public il::Algorithm {
 public:
  void run(il::StageContext& ctx) override {
    const auto& p = ctx.params();
    const auto a = il::read_fields<CollectArgs>(p);
    il::EnvFactory envs = ctx.env_factory();
    auto policy = ctx.policy_or_checkpoint("policy", "checkpoint", envs);
    auto seeds = p.get_seeds("seeds");
    auto parts = a.parts;
    if (parts.empty()) parts = envs.observation_space().names();
    il::DatasetMeta meta;
    meta.env = il::component_to_yaml(p.get_component("env"));
    meta.source = il::component_to_yaml(policy->component());
    meta.algorithm = "collect";
    meta.layout = a.minari ? il::DatasetLayout::Minari : il::DatasetLayout::SingleFile;
    meta.dataset_id = il::default_dataset_id(a.dataset_id, p.get_component("env").plugin, ctx.name());
    auto out = ctx.output_path("dataset", meta.layout == il::DatasetLayout::Minari ? "dataset" : "dataset.h5");
    il::DatasetWriter writer(out, envs.observation_space(), envs.action_space(), meta, parts);
    il::RolloutOptions ro;
    ro.parallel_envs = static_cast<int>(a.parallel_envs);
    ro.threads = ctx.threads();
    ro.deterministic = a.deterministic;
    ro.extra_parts = parts;
    std::vector<int> handle(static_cast<std::size_t>(ro.parallel_envs), -1);
    std::vector<std::vector<float>> pending(handle.size());
    il::Transitions first(envs.observation_space(), parts, envs.action_space().dim());
    int64_t first_seed = seeds.empty() ? -1 : seeds[0];
    il::Progress progress(ctx.name(), static_cast<int64_t>(seeds.size()), "episodes");
    il::RolloutHooks hooks;
    hooks.on_action = [&](int slot, int64_t seed, int64_t t, const il::Observation& obs, std::span<const float> a) {
      if (t == 0) handle[slot] = writer.begin_episode(seed);
      pending[slot].assign(a.begin(), a.end());
      // The obs slot is overwritten by the step; keep a copy until the outcome is known.
      cache_.resize(handle.size());
      cache_[slot].assign(obs, parts);
      if (seed == first_seed) first.add(obs, a);
    };
    hooks.on_outcome = [&](int slot, int64_t, int64_t, const il::StepResult& r, const il::Info&,
                           const il::Observation& next) {
      writer.add_step(handle[slot], cache_[slot].view(), pending[slot], r.reward, r.terminated, r.truncated);
      if (r.terminated || r.truncated) {
        writer.end_episode(handle[slot], next);
        progress.update(writer.episodes_written());
      }
    };
    auto t0 = std::chrono::steady_clock::now();
    auto results = il::run_episodes(*policy, envs, seeds, ro, hooks);
    const double rollout_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    progress.finish();
    writer.commit();
    auto eval = il::make_eval_result(std::move(results));
    ctx.summary()["episodes"] = writer.episodes_written();
    ctx.summary()["transitions"] = writer.steps_written();
    ctx.summary()["mean_return"] = eval.mean_reward;
    ctx.summary()["std_return"] = eval.std_reward;
    ctx.summary()["time_split"] = {{"rollouts", rollout_s}};  // docs/plugins.md
    ctx.log_metrics(0, {{"demo/episodes", static_cast<double>(writer.episodes_written())},
                        {"demo/transitions", static_cast<double>(writer.steps_written())},
                        {"demo/mean_return", eval.mean_reward}});
    ctx.log().info("{}: {} episodes, {} transitions, mean return {:.1f} -> {}", ctx.name(), writer.episodes_written(),
                   writer.steps_written(), eval.mean_reward, out.string());
    if (std::find(parts.begin(), parts.end(), "pixels") != parts.end())
      write_samples(first, first.size(), ctx.dir() / "samples.png");
  }

 private:
  // A copy of one observation (the parts being stored) taken before the env overwrites it.
  struct ObsCopy {
    il::ObservationBatch batch;
    void assign(const il::Observation& obs, const std::vector<std::string>& parts) {
      if (batch.size() == 0) batch = il::ObservationBatch(obs.space(), 1);
      il::Observation v = batch.at(0);
      for (const auto& p : parts) {
        int k = obs.index(p);
        std::memcpy(v.bytes(k), obs.bytes(k), obs.space().parts[k].box.bytes());
      }
    }
    il::Observation view() { return batch.at(0); }
  };
  std::vector<ObsCopy> cache_;
};

void describe(il::Schema& s) {
  s.add_component("env", il::PluginKind::Env, "Environment (default: the experiment's env)");
  s.add_component("policy", il::PluginKind::Policy, "The demonstrator as a policy plugin (e.g. a scripted expert)")
      .optional();
  s.add_artifact("checkpoint", "The demonstrator as a saved policy: '@stage/policy' or a path").optional();
  s.add_seeds("seeds", "0:50", "One episode per seed; keep them disjoint from the evaluation seeds");
  il::declare_fields<CollectArgs>(s);
}

void validate(const il::Params& p) {
  il::require_one_of(p, "policy", "checkpoint");
  if (const auto a = il::read_fields<CollectArgs>(p); !a.dataset_id.empty()) il::check_dataset_id(a.dataset_id);
}

il::PluginObject* create(const il::Params&, const il::CreateContext&) { return new Collect(); }
const char* const kOutputs[] = {"dataset", nullptr};

}  // namespace

IL_PLUGIN_V(il::PluginKind::Algorithm, "Records a demonstrator's episodes into a dataset (Minari layout, HDF5)",
            nullptr, describe, create, kOutputs, validate)
