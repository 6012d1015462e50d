// Shared imitation-learning code of the `bc`, `dagger` and `shift` plugins and of out-of-tree
// imitation plugins (the shared library il_imitation, CMake target il::imitation): supervised
// regression of an il::nn::ActionRegressor on expert-labelled transitions, expert-labelled
// rollouts of a learner/expert mixture (DAgger's data collection), the distribution-shift
// diagnostic, and DAgger's beta schedules.
// Includes torch: include it only from torch translation units.
#pragma once
#include <cstdint>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "il/algorithm.h"
#include "il/dataset.h"
#include "il/nn/torch_policy.h"
#include "il/stage.h"

namespace il {
class DatasetWriter;
}

namespace il::imitation {

using EpisodeRows = std::vector<std::pair<int64_t, int64_t>>;  // [begin, end) per episode

// Train/validation split by episode, never by transition: the LAST ceil(val_fraction * E)
// episodes are validation (none when val_fraction is 0 or there is only one episode; at least one
// training episode always stays). Deterministic, so every stage reading the same dataset with the
// same fraction (bc, shift, dagger) agrees on which expert states are held out.
struct Split {
  std::vector<int64_t> train, val;  // row indices
  int64_t train_episodes = 0, val_episodes = 0;
};
Split split_by_episode(const EpisodeRows& episodes, double val_fraction);
// The first `max_episodes` episodes (0: all) of a list of episode rows.
EpisodeRows first_episodes(const EpisodeRows& episodes, int64_t max_episodes);
std::vector<int64_t> rows_of(const EpisodeRows& episodes);

// Zero-copy tensors over Transitions (valid while `t` lives and is not appended to).
torch::Tensor obs_tensor(const Transitions& t, const std::string& part);  // [N, *shape] uint8/float32
torch::Tensor label_tensor(const Transitions& t);                         // [N, action_dim] float32

struct TrainOptions {
  int64_t epochs = 20, batch_size = 64;
  double lr = 3e-4;
  int64_t patience = 0;   // early stopping after this many epochs without a better val loss (0: off)
  bool keep_best = true;  // with a validation set: end with the parameters of the best val epoch
  uint64_t seed = 0;      // shuffling
  // Validate after every epoch (a per-epoch curve), or only after the last one (one pass where the
  // caller reads only the final loss). keep_best and patience need every epoch's loss and imply it.
  bool validate_every_epoch = true;
};
struct EpochStats {
  int64_t epoch = 0;  // 1-based
  double train_loss = 0;
  double val_loss = std::numeric_limits<double>::quiet_NaN();  // NaN without validation rows
  double samples_per_s = 0;                                    // training samples / training seconds
  double seconds = 0;                                          // training + validation
  int64_t samples = 0;
  // The same validation pass's imitation loss in env action space (action_mse); NaN when the epoch
  // was not validated.
  double val_action_mse = std::numeric_limits<double>::quiet_NaN();
};
struct TrainResult {
  std::vector<EpochStats> epochs;
  int64_t best_epoch = 0;  // 0: no validation
  double best_val_loss = std::numeric_limits<double>::quiet_NaN();
  double samples_per_s = 0;  // over all epochs
  bool stopped_early = false;
  // Where the time went: the optimizer loop and the validation passes (a stage's time_split).
  double train_seconds = 0, val_seconds = 0;
  int64_t samples = 0;  // samples through the optimizer, all epochs
  // action_mse of the returned weights on the validation rows (the expert-state half of the shift
  // diagnostic, so that it needs no second pass); NaN when unknown.
  double final_val_action_mse = std::numeric_limits<double>::quiet_NaN();
};

// A copy of a module's parameters and buffers, and putting one back (keep_best, DAgger's round
// selection).
std::vector<torch::Tensor> snapshot(torch::nn::Module& m);
void restore(torch::nn::Module& m, const std::vector<torch::Tensor>& s);

// The element-wise mean of a module's weights over several moments (DAgger's average_from):
// floating-point parameters and buffers are summed in double in the order added and divided once,
// so the mean does not depend on anything but the weights and their order; other buffers keep
// the module's values.
class WeightAverage {
 public:
  void add(torch::nn::Module& m);
  void assign_to(torch::nn::Module& m) const;  // the mean so far; needs count() > 0
  int64_t count() const { return count_; }

 private:
  std::vector<torch::Tensor> sum_;
  int64_t count_ = 0;
};

// MSE between forward(obs) and to_network(label), Adam, minibatches gathered from the whole
// dataset tensor with index_select over a seeded permutation per epoch.
TrainResult train_regressor(nn::ActionRegressor& policy, const torch::Tensor& obs, const torch::Tensor& labels,
                            const std::vector<int64_t>& train_rows, const std::vector<int64_t>& val_rows,
                            const TrainOptions& options, const std::function<void(const EpochStats&)>& on_epoch = {});
// Mean training loss (network space) over rows; NaN for no rows.
double regression_loss(nn::ActionRegressor& policy, const torch::Tensor& obs, const torch::Tensor& labels,
                       const std::vector<int64_t>& rows, int64_t batch = 256);
// The imitation loss in env action space: mean over rows and action dims of
// (to_env(forward(obs)) - expert_action)^2; NaN for no rows.
double action_mse(nn::ActionRegressor& policy, const torch::Tensor& obs, const torch::Tensor& labels,
                  const std::vector<int64_t>& rows, int64_t batch = 256);

// Throughput of the same optimisation step on (a) one fixed in-memory batch (the raw libtorch
// loop) and (b) batches gathered by the training pipeline (permutation + index_select), measured
// alternately in blocks so machine load affects both alike. Samples per second.
struct Throughput {
  double raw = 0, pipeline = 0;
  int64_t batches = 0, batch_size = 0;
};
Throughput bench_throughput(nn::ActionRegressor& policy, const torch::Tensor& obs, const torch::Tensor& labels,
                            const std::vector<int64_t>& rows, int64_t batch_size, int64_t batches, double lr,
                            uint64_t seed);

// ---- DAgger ----
enum class BetaSchedule { Constant, Linear, Exponential };
BetaSchedule parse_beta_schedule(const std::string& name);
// beta for DAgger round i = 1..rounds (round 0 would be the pure-expert demonstrations, beta 1):
//   constant:    beta0
//   linear:      beta0 * (1 - (i - 1) / rounds)   (beta0 in round 1, decreasing to 0 after the last)
//   exponential: p^i                               (Ross et al. 2011's beta_i = p^(i-1), counting
//                                                   the demonstrations as their first iteration)
double beta_for_round(BetaSchedule s, int64_t round, int64_t rounds, double beta0, double p);

// Rolls out the mixture: at every step each env copy executes the expert's action with
// probability beta (an independent Bernoulli draw per step and copy from a generator seeded with
// `seed`), the learner's otherwise. Every visited state is stored with the EXPERT's action as its
// label, whoever acted. The expert may read another observation part than the learner.
struct MixtureOptions {
  double beta = 0;
  uint64_t seed = 0;
  int parallel_envs = 8;
  int threads = 1;
  std::vector<std::string> store_parts;   // parts kept in `data` (empty: the learner's part)
  DatasetWriter* writer = nullptr;        // optional: also record the episodes (labels + actions taken)
  std::vector<std::string> writer_parts;  // parts the writer stores (must be produced)
};
struct LabelledRollout {
  Transitions data;          // episodes contiguous, in completion order
  EpisodeRows episode_rows;  // rows of each episode in `data`
  std::vector<EpisodeResult> episodes;
  int64_t expert_steps = 0;  // steps where the expert's action was executed
  int64_t steps = 0;
};
LabelledRollout rollout_labelled(Policy& learner, Policy& expert, const EnvFactory& envs,
                                 const std::vector<int64_t>& seeds, const MixtureOptions& options);

// ---- distribution-shift diagnostic ----
// The imitation loss (env action space, action_mse) of the learner on held-out expert states and
// on the states the learner visits when it drives alone (beta = 0), labelled by the expert.
struct ShiftResult {
  double expert_states_loss = std::numeric_limits<double>::quiet_NaN();
  int64_t expert_states = 0;
  double learner_states_loss = std::numeric_limits<double>::quiet_NaN();
  int64_t learner_states = 0;
  double learner_mean_reward = 0;
  int64_t learner_episodes = 0;
};
ShiftResult shift_diagnostic(nn::ActionRegressor& learner, Policy& expert, const EnvFactory& envs,
                             const torch::Tensor& expert_obs, const torch::Tensor& expert_labels,
                             const std::vector<int64_t>& expert_rows, const std::vector<int64_t>& learner_seeds,
                             const MixtureOptions& options);
// The same with the expert-state loss already known (TrainResult::final_val_action_mse for the
// same weights and rows): the held-out states are not run through the learner again.
ShiftResult shift_diagnostic(nn::ActionRegressor& learner, Policy& expert, const EnvFactory& envs,
                             double expert_states_loss, int64_t expert_states,
                             const std::vector<int64_t>& learner_seeds, const MixtureOptions& options);
MetricList shift_metrics(const ShiftResult& r);  // shift/expert_states_loss, shift/learner_states_loss, ...

// Thread count for libtorch: `param` if > 0, else the stage's threads.
int torch_threads(const StageContext& ctx, const std::string& param = "torch_threads");

}  // namespace il::imitation
