// StageContext and EnvFactory: what a stage sees of its run (il/stage.h, il/factory.h). The host
// (il/run.h) builds one StageContext per stage; everything here reaches plugins only through
// PluginFactory, so the SDK does not know the registry.
#include "il/stage.h"
#include "il/threadpool.h"

#include <spdlog/spdlog.h>

#include <atomic>
#include <nlohmann/json.hpp>

#include "il/algorithm.h"
#include "il/checkpoint.h"
#include "il/env.h"
#include "il/files.h"
#include "il/policy.h"

namespace il {

using nlohmann::json;

PluginFactory::~PluginFactory() = default;

void PluginFactory::throw_wrong_interface(const ComponentSpec& spec) {
  throw Error(spec.loc.str() + ": plugin '" + spec.plugin + "' does not implement the " + kind_name(spec.kind) +
              " interface it declares");
}

uint64_t mix_seed(uint64_t seed, const std::string& purpose) {
  // FNV-1a of the purpose, then splitmix64 of the combination: cheap, stable across platforms.
  uint64_t h = 1469598103934665603ull;
  for (unsigned char c : purpose) h = (h ^ c) * 1099511628211ull;
  uint64_t z = seed * 0x9E3779B97F4A7C15ull ^ h;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return (z ^ (z >> 31)) >> 1;  // 63 bits: fits every consumer's signed seed
}

// --- EnvFactory ---------------------------------------------------------------------------------

EnvFactory::EnvFactory(PluginFactory& plugins, ComponentSpec spec) : plugins_(&plugins), spec_(std::move(spec)) {}

std::shared_ptr<Env> EnvFactory::make() const { return plugins_->create_as<Env>(spec_); }

const ObservationSpace& EnvFactory::observation_space() const {
  if (!obs_) {
    auto e = make();
    obs_ = std::make_shared<ObservationSpace>(e->observation_space());
    act_ = std::make_shared<ActionSpace>(e->action_space());
  }
  return *obs_;
}

const ActionSpace& EnvFactory::action_space() const {
  observation_space();
  return *act_;
}

// --- StageContext -------------------------------------------------------------------------------

static std::atomic<bool> g_stop{false};
static_assert(std::atomic<bool>::is_always_lock_free, "set from a signal handler");
bool StageContext::stop_requested() { return g_stop; }
void StageContext::set_stop_requested(bool stop) { g_stop = stop; }

StageContext::StageContext(std::string name, const Params& params, uint64_t seed, int threads, fs::path run_dir,
                           PluginFactory& plugins, MetricsWriter* metrics, std::shared_ptr<spdlog::logger> log,
                           const std::vector<std::pair<std::string, fs::path>>* artifacts)
    : name_(std::move(name)),
      params_(params),
      seed_(seed),
      threads_(threads),
      run_dir_(std::move(run_dir)),
      plugins_(&plugins),
      metrics_(metrics),
      log_(log ? std::move(log) : spdlog::default_logger()),
      artifacts_(artifacts) {
  begin_compute_scope(threads_);  // a stage's torch policies use its threads, not an earlier stage's
}

fs::path StageContext::dir() const {
  fs::path d = run_dir_ / name_;
  fs::create_directories(d);
  return d;
}

fs::path StageContext::output_path(const std::string& artifact, const std::string& file_name) {
  fs::path p = dir() / (file_name.empty() ? artifact : file_name);
  for (auto& o : outputs_)
    if (o.first == artifact) return p;
  outputs_.emplace_back(artifact, p);
  return p;
}

fs::path StageContext::input_path(const std::string& param) const {
  const std::string& ref = params_.get_string(param);
  if (ref.empty() || ref[0] != '@') return fs::path(ref);
  std::string body = ref.substr(1);
  std::string stage = body, out;
  if (auto slash = body.find('/'); slash != std::string::npos)
    stage = body.substr(0, slash), out = body.substr(slash + 1);
  if (artifacts_) {
    for (const auto& [key, path] : *artifacts_) {
      auto slash = key.find('/');
      if (key.substr(0, slash) == stage && (out.empty() || key.substr(slash + 1) == out)) return path;
    }
  }
  throw Error(params_.loc(param).str() + ": " + name_ + "." + param + ": artifact '" + ref +
              "' has not been produced (did its stage complete?)");
}

EnvFactory StageContext::env_factory(const std::string& param) const {
  return EnvFactory(*plugins_, params_.get_component(param));
}

std::shared_ptr<Policy> StageContext::make_policy(const std::string& param, const ObservationSpace& obs,
                                                  const ActionSpace& act) {
  // The n-th policy this stage makes gets its own seed: same spec and seed, same initial weights.
  CreateContext c{&obs, &act, mix_seed(seed_, "policy/" + param + "/" + std::to_string(policies_made_++))};
  return plugins_->create_as<Policy>(params_.get_component(param), c);
}

std::shared_ptr<Policy> StageContext::load_policy(const fs::path& checkpoint) {
  return il::load_policy(checkpoint, *plugins_);
}

std::shared_ptr<Policy> StageContext::policy_or_checkpoint(const std::string& policy_param,
                                                           const std::string& checkpoint_param,
                                                           const EnvFactory& envs) {
  if (params_.has(checkpoint_param)) return load_policy(input_path(checkpoint_param));
  return make_policy(policy_param, envs.observation_space(), envs.action_space());
}

std::shared_ptr<Evaluator> StageContext::make_evaluator(const std::string& param) {
  ComponentSpec spec = params_.get_component(param);
  spec.kind = PluginKind::Evaluator;
  return plugins_->create_as<Evaluator>(spec);
}

fs::path StageContext::checkpoint_dir() const { return dir() / "checkpoint"; }

void StageContext::commit_checkpoint(AtomicFile& checkpoint) {
  const json journal = {{"metrics", metrics_ ? metrics_->mark() : json()}, {"summary", summary_}};
  write_file_atomic(checkpoint.temp_path() / kJournalFile, journal.dump() + "\n");
  checkpoint.commit();
}

void StageContext::log_metrics(int64_t step, const MetricList& metrics) {
  if (metrics_) metrics_->write(name_, step, metrics);
}

}  // namespace il
