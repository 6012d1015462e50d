// What a running stage sees: its parameters, seed, directory, inputs and outputs (artifacts),
// factories for environments and policies, metrics, log and summary.
#pragma once
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "il/factory.h"
#include "il/metrics.h"
#include "il/params.h"
#include "il/spaces.h"

namespace spdlog {
class logger;
}

namespace il {

class Env;
class Policy;
class Evaluator;
class MetricsWriter;
class AtomicFile;
namespace fs = std::filesystem;

class StageContext {
 public:
  StageContext(std::string name, const Params& params, uint64_t seed, int threads, fs::path run_dir,
               PluginFactory& plugins, MetricsWriter* metrics, std::shared_ptr<spdlog::logger> log,
               const std::vector<std::pair<std::string, fs::path>>* artifacts);

  const std::string& name() const { return name_; }
  const Params& params() const { return params_; }
  // The stage's seed: the experiment seed mixed with the stage name, so stages draw independent
  // streams and re-running one stage alone reproduces it.
  uint64_t seed() const { return seed_; }
  int threads() const { return threads_; }
  const fs::path& run_dir() const { return run_dir_; }
  fs::path dir() const;  // run_dir/<stage>, created on first use

  // Where to write a declared output artifact (run_dir/<stage>/<file_name or artifact>); recorded
  // when the stage ends successfully.
  fs::path output_path(const std::string& artifact, const std::string& file_name = "");
  // Resolves an Artifact parameter: "@stage/output" inside this run, or a path.
  fs::path input_path(const std::string& param) const;

  PluginFactory& plugins() { return *plugins_; }
  EnvFactory env_factory(const std::string& param = "env") const;
  std::shared_ptr<Policy> make_policy(const std::string& param, const ObservationSpace& obs, const ActionSpace& act);
  std::shared_ptr<Policy> load_policy(const fs::path& checkpoint);
  // The policy a stage acts with, given either as a plugin component (`policy_param`) or as a
  // checkpoint artifact (`checkpoint_param`), whichever is set.
  std::shared_ptr<Policy> policy_or_checkpoint(const std::string& policy_param, const std::string& checkpoint_param,
                                               const EnvFactory& envs);
  std::shared_ptr<Evaluator> make_evaluator(const std::string& param);

  // Resumable stages keep their state in checkpoint_dir() (run_dir/<stage>/checkpoint): write it
  // into an AtomicFile's temporary folder and hand that to commit_checkpoint(), which adds the
  // journal (how far the metrics had got, the summary so far) and renames it into place. When a
  // killed stage is resumed the runner rewinds the metrics to the checkpoint's journal and
  // restores summary(); the stage finds its checkpoint and continues. A stage that is run anew
  // (not resumed) finds no checkpoint.
  fs::path checkpoint_dir() const;
  void commit_checkpoint(AtomicFile& checkpoint);

  void log_metrics(int64_t step, const MetricList& metrics);
  spdlog::logger& log() { return *log_; }
  nlohmann::json& summary() { return summary_; }
  const std::vector<std::pair<std::string, fs::path>>& outputs() const { return outputs_; }
  // True once the user pressed Ctrl-C; long stages checkpoint and return.
  static bool stop_requested();
  // Set by the host: true from its SIGINT handler (a lock-free atomic store, async-signal-safe),
  // false when a run starts.
  static void set_stop_requested(bool stop);
  // In a committed checkpoint: {"metrics": MetricsWriter::mark(), "summary": summary()}; the
  // host reads it back when it resumes the stage.
  static constexpr const char* kJournalFile = "journal.json";

 private:
  std::string name_;
  const Params& params_;
  uint64_t seed_;
  int threads_;
  fs::path run_dir_;
  PluginFactory* plugins_;
  MetricsWriter* metrics_;
  std::shared_ptr<spdlog::logger> log_;
  const std::vector<std::pair<std::string, fs::path>>* artifacts_;  // outputs of completed stages
  std::vector<std::pair<std::string, fs::path>> outputs_;
  uint64_t policies_made_ = 0;  // distinct seeds for successive make_policy() calls
  nlohmann::json summary_ = nlohmann::json::object();
};

// Seed derivation shared by everything that needs independent streams.
uint64_t mix_seed(uint64_t seed, const std::string& purpose);

}  // namespace il
