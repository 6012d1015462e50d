#include "il/imitation.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <random>
#include <tuple>
#include <utility>

#include "il/nn/fused_adam.h"
#include "il/rollout.h"
#include "il/stage.h"

namespace il::imitation {

namespace {
using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

torch::Tensor rows_tensor(const std::vector<int64_t>& rows) {
  return torch::from_blob(const_cast<int64_t*>(rows.data()), {static_cast<int64_t>(rows.size())}, torch::kInt64);
}

// A per-slot copy of one observation (selected parts) taken before the env overwrites the slot.
struct ObsCopy {
  ObservationBatch batch;
  void assign(const Observation& obs, const std::vector<std::string>& parts) {
    if (batch.size() == 0) batch = ObservationBatch(obs.space(), 1);
    Observation v = batch.at(0);
    for (const auto& p : parts) {
      int k = obs.index(p);
      std::memcpy(v.bytes(k), obs.bytes(k), obs.space().parts[static_cast<std::size_t>(k)].box.bytes());
    }
  }
  Observation view() { return batch.at(0); }
};
}  // namespace

Split split_by_episode(const EpisodeRows& episodes, double val_fraction) {
  Split s;
  const auto e = static_cast<int64_t>(episodes.size());
  int64_t nval =
      val_fraction > 0 && e >= 2 ? static_cast<int64_t>(std::ceil(val_fraction * static_cast<double>(e))) : 0;
  nval = std::min(nval, e - 1);
  for (int64_t i = 0; i < e; ++i) {
    auto& dst = i < e - nval ? s.train : s.val;
    for (int64_t r = episodes[i].first; r < episodes[i].second; ++r) dst.push_back(r);
  }
  s.val_episodes = std::max<int64_t>(nval, 0);
  s.train_episodes = e - s.val_episodes;
  return s;
}

EpisodeRows first_episodes(const EpisodeRows& episodes, int64_t max_episodes) {
  if (max_episodes <= 0 || max_episodes >= static_cast<int64_t>(episodes.size())) return episodes;
  return EpisodeRows(episodes.begin(), episodes.begin() + max_episodes);
}

std::vector<int64_t> rows_of(const EpisodeRows& episodes) {
  std::vector<int64_t> r;
  for (const auto& [b, e] : episodes)
    for (int64_t i = b; i < e; ++i) r.push_back(i);
  return r;
}

torch::Tensor obs_tensor(const Transitions& t, const std::string& part) {
  const Box* box = nullptr;
  for (std::size_t i = 0; i < t.parts().size(); ++i)
    if (t.parts()[i] == part) box = &t.space().parts[i].box;
  if (!box) throw Error("transitions hold no observation part '" + part + "'");
  std::vector<int64_t> shape{t.size()};
  shape.insert(shape.end(), box->shape.begin(), box->shape.end());
  auto dtype = box->dtype == DType::UInt8 ? torch::kUInt8 : torch::kFloat32;
  if (t.size() == 0) return torch::empty(shape, torch::TensorOptions().dtype(dtype));
  return torch::from_blob(const_cast<uint8_t*>(t.part(part)), shape, torch::TensorOptions().dtype(dtype));
}

torch::Tensor label_tensor(const Transitions& t) {
  if (t.size() == 0) return torch::empty({0, t.action_dim()});
  return torch::from_blob(const_cast<float*>(t.actions()), {t.size(), t.action_dim()}, torch::kFloat32);
}

namespace {
template <class F>
double batched_mean(const std::vector<int64_t>& rows, int64_t batch, F&& f) {
  if (rows.empty()) return std::numeric_limits<double>::quiet_NaN();
  torch::NoGradGuard ng;
  auto idx = rows_tensor(rows);
  double sum = 0;
  const auto n = static_cast<int64_t>(rows.size());
  for (int64_t b = 0; b < n; b += batch) {
    auto i = idx.slice(0, b, std::min(n, b + batch));
    sum += f(i) * static_cast<double>(i.size(0));
  }
  return sum / static_cast<double>(n);
}

}  // namespace

namespace {
// A module's parameters, then its buffers: the order snapshot, restore and WeightAverage share.
std::vector<torch::Tensor> weights_of(torch::nn::Module& m) {
  std::vector<torch::Tensor> w = m.parameters();
  for (auto& b : m.buffers()) w.push_back(b);
  return w;
}
}  // namespace

std::vector<torch::Tensor> snapshot(torch::nn::Module& m) {
  std::vector<torch::Tensor> s;
  for (auto& t : weights_of(m)) s.push_back(t.detach().clone());
  return s;
}
void restore(torch::nn::Module& m, const std::vector<torch::Tensor>& s) {
  torch::NoGradGuard ng;
  std::size_t k = 0;
  for (auto& t : weights_of(m)) t.copy_(s[k++]);
}

void WeightAverage::add(torch::nn::Module& m) {
  torch::NoGradGuard ng;
  const auto w = weights_of(m);
  if (sum_.empty()) {
    for (const auto& t : w) sum_.push_back(t.is_floating_point() ? t.detach().to(torch::kFloat64) : torch::Tensor());
  } else {
    if (sum_.size() != w.size()) throw Error("weight average: the module's tensors changed between rounds");
    for (std::size_t k = 0; k < w.size(); ++k)
      if (sum_[k].defined()) sum_[k] += w[k].detach().to(torch::kFloat64);
  }
  ++count_;
}

void WeightAverage::assign_to(torch::nn::Module& m) const {
  torch::NoGradGuard ng;
  auto w = weights_of(m);
  if (count_ == 0 || sum_.size() != w.size()) throw Error("weight average: nothing averaged for this module");
  for (std::size_t k = 0; k < w.size(); ++k)
    if (sum_[k].defined()) w[k].copy_(sum_[k] / static_cast<double>(count_));
}

double regression_loss(nn::ActionRegressor& policy, const torch::Tensor& obs, const torch::Tensor& labels,
                       const std::vector<int64_t>& rows, int64_t batch) {
  return batched_mean(rows, batch, [&](const torch::Tensor& i) {
    return torch::mse_loss(policy.forward(obs.index_select(0, i)), policy.to_network(labels.index_select(0, i)))
        .item<double>();
  });
}

double action_mse(nn::ActionRegressor& policy, const torch::Tensor& obs, const torch::Tensor& labels,
                  const std::vector<int64_t>& rows, int64_t batch) {
  return batched_mean(rows, batch, [&](const torch::Tensor& i) {
    return torch::mse_loss(policy.to_env(policy.forward(obs.index_select(0, i))), labels.index_select(0, i))
        .item<double>();
  });
}

namespace {
// regression_loss and action_mse from one forward pass over the rows: the same batches, so the same
// bits as the two calls.
std::pair<double, double> validation_losses(nn::ActionRegressor& policy, const torch::Tensor& obs,
                                            const torch::Tensor& labels, const std::vector<int64_t>& rows,
                                            int64_t batch = 256) {
  double action_sum = 0;
  const double loss = batched_mean(rows, batch, [&](const torch::Tensor& i) {
    auto out = policy.forward(obs.index_select(0, i));
    auto y = labels.index_select(0, i);
    action_sum += torch::mse_loss(policy.to_env(out), y).item<double>() * static_cast<double>(i.size(0));
    return torch::mse_loss(out, policy.to_network(y)).item<double>();
  });
  return {loss, rows.empty() ? loss : action_sum / static_cast<double>(rows.size())};
}
}  // namespace

TrainResult train_regressor(nn::ActionRegressor& policy, const torch::Tensor& obs, const torch::Tensor& labels,
                            const std::vector<int64_t>& train_rows, const std::vector<int64_t>& val_rows,
                            const TrainOptions& opt, const std::function<void(const EpochStats&)>& on_epoch) {
  TrainResult res;
  if (train_rows.empty()) throw Error("behaviour cloning needs at least one training transition");
  torch::nn::Module& m = policy.module();
  nn::FusedAdam adam(m.parameters(), opt.lr);  // torch::optim::Adam's bits in one pass a parameter
  auto gen = at::make_generator<at::CPUGeneratorImpl>(opt.seed);
  auto train_idx = rows_tensor(train_rows).clone();
  const int64_t n = train_idx.size(0);
  const bool has_val = !val_rows.empty();
  std::vector<torch::Tensor> best;
  int64_t since_best = 0;
  double total_train_s = 0;
  int64_t total_samples = 0;
  for (int64_t epoch = 1; epoch <= opt.epochs; ++epoch) {
    if (StageContext::stop_requested()) break;
    auto t0 = Clock::now();
    m.train();
    auto perm = train_idx.index_select(0, torch::randperm(n, gen, torch::kInt64));
    double loss_sum = 0;
    for (int64_t b = 0; b < n; b += opt.batch_size) {
      if (StageContext::stop_requested()) break;  // Ctrl-C: within a batch, not an epoch (BC's are ~8 s)
      auto i = perm.slice(0, b, std::min(n, b + opt.batch_size));
      auto x = obs.index_select(0, i);
      auto y = policy.to_network(labels.index_select(0, i));
      adam.zero_grad();
      auto loss = torch::mse_loss(policy.forward(x), y);
      loss.backward();
      adam.step();
      loss_sum += loss.item<double>() * static_cast<double>(i.size(0));
    }
    if (StageContext::stop_requested()) break;  // no record of a part epoch: the stage is re-run
    EpochStats st;
    st.epoch = epoch;
    const double train_s = seconds_since(t0);
    total_train_s += train_s;
    total_samples += n;
    st.samples = n;
    st.train_loss = loss_sum / static_cast<double>(n);
    st.samples_per_s = static_cast<double>(n) / train_s;
    m.eval();
    const bool validate =
        has_val && (opt.validate_every_epoch || opt.keep_best || opt.patience > 0 || epoch == opt.epochs);
    if (validate) std::tie(st.val_loss, st.val_action_mse) = validation_losses(policy, obs, labels, val_rows);
    st.seconds = seconds_since(t0);
    res.val_seconds += st.seconds - train_s;
    res.epochs.push_back(st);
    if (validate) {
      if (res.best_epoch == 0 || st.val_loss < res.best_val_loss) {
        res.best_epoch = epoch, res.best_val_loss = st.val_loss, since_best = 0;
        if (opt.keep_best || opt.patience > 0) best = snapshot(m);
      } else {
        ++since_best;
      }
    }
    if (on_epoch) on_epoch(st);
    if (has_val && opt.patience > 0 && since_best >= opt.patience) {
      res.stopped_early = true;
      break;
    }
  }
  m.eval();
  const bool restored = has_val && !best.empty() && (opt.keep_best || opt.patience > 0);
  if (restored) restore(m, best);
  if (!res.epochs.empty())
    res.final_val_action_mse = restored ? res.epochs[static_cast<std::size_t>(res.best_epoch - 1)].val_action_mse
                                        : res.epochs.back().val_action_mse;
  res.samples_per_s = total_train_s > 0 ? static_cast<double>(total_samples) / total_train_s : 0;
  res.train_seconds = total_train_s;
  res.samples = total_samples;
  return res;
}

Throughput bench_throughput(nn::ActionRegressor& policy, const torch::Tensor& obs, const torch::Tensor& labels,
                            const std::vector<int64_t>& rows, int64_t batch_size, int64_t batches, double lr,
                            uint64_t seed) {
  Throughput r;
  r.batch_size = batch_size;
  if (rows.empty() || batches <= 0) return r;
  torch::nn::Module& m = policy.module();
  auto saved = snapshot(m);
  m.train();
  nn::FusedAdam adam(m.parameters(), lr);
  auto gen = at::make_generator<at::CPUGeneratorImpl>(seed);
  auto idx = rows_tensor(rows).clone();
  const int64_t n = idx.size(0);
  // The raw loop: one batch that is already an in-memory tensor, as in a plain libtorch script.
  auto first = idx.slice(0, 0, std::min(n, batch_size));
  torch::Tensor raw_x = obs.index_select(0, first).clone(), raw_y = labels.index_select(0, first).clone();
  auto step = [&](const torch::Tensor& x, const torch::Tensor& a) {
    adam.zero_grad();
    auto loss = torch::mse_loss(policy.forward(x), policy.to_network(a));
    loss.backward();
    adam.step();
    return loss.item<double>();
  };
  torch::Tensor perm = idx.index_select(0, torch::randperm(n, gen, torch::kInt64));
  int64_t pos = 0;
  auto pipeline_step = [&] {
    if (pos + batch_size > n) perm = idx.index_select(0, torch::randperm(n, gen, torch::kInt64)), pos = 0;
    auto i = perm.slice(0, pos, std::min(n, pos + batch_size));
    pos += batch_size;
    return step(obs.index_select(0, i), labels.index_select(0, i));
  };
  for (int k = 0; k < 3; ++k) step(raw_x, raw_y), pipeline_step();  // warm-up
  double raw_s = 0, pipe_s = 0;
  int64_t raw_n = 0, pipe_n = 0;
  const int64_t block = 5;
  for (int64_t done = 0; done < batches; done += block) {
    const int64_t k = std::min(block, batches - done);
    auto t0 = Clock::now();
    for (int64_t j = 0; j < k; ++j) step(raw_x, raw_y);
    raw_s += seconds_since(t0);
    raw_n += k * raw_x.size(0);
    t0 = Clock::now();
    for (int64_t j = 0; j < k; ++j) pipeline_step();
    pipe_s += seconds_since(t0);
    pipe_n += k * std::min(n, batch_size);
  }
  restore(m, saved);
  m.eval();
  r.batches = batches;
  r.raw = static_cast<double>(raw_n) / raw_s;
  r.pipeline = static_cast<double>(pipe_n) / pipe_s;
  return r;
}

BetaSchedule parse_beta_schedule(const std::string& name) {
  if (name == "constant") return BetaSchedule::Constant;
  if (name == "linear") return BetaSchedule::Linear;
  if (name == "exponential") return BetaSchedule::Exponential;
  throw Error("unknown beta schedule '" + name + "' (constant, linear, exponential)");
}

double beta_for_round(BetaSchedule s, int64_t round, int64_t rounds, double beta0, double p) {
  switch (s) {
    case BetaSchedule::Constant:
      return beta0;
    case BetaSchedule::Linear:
      return rounds <= 0 ? 0.0
                         : std::max(0.0, beta0 * (1.0 - static_cast<double>(round - 1) / static_cast<double>(rounds)));
    case BetaSchedule::Exponential:
      return std::pow(p, static_cast<double>(round));
  }
  return 0;
}

LabelledRollout rollout_labelled(Policy& learner, Policy& expert, const EnvFactory& envs,
                                 const std::vector<int64_t>& seeds, const MixtureOptions& opt) {
  const ObservationSpace& space = envs.observation_space();
  const int64_t dim = envs.action_space().dim();
  std::vector<std::string> store = opt.store_parts;
  if (store.empty()) store = {learner.observation_part()};
  LabelledRollout out;
  out.data = Transitions(space, store, dim);

  RolloutOptions ro;
  ro.parallel_envs = opt.parallel_envs;
  ro.threads = opt.threads;
  ro.deterministic = true;
  ro.extra_parts = store;
  ro.extra_parts.push_back(expert.observation_part());
  ro.extra_parts.insert(ro.extra_parts.end(), opt.writer_parts.begin(), opt.writer_parts.end());
  const auto slots = static_cast<std::size_t>(std::max(1, opt.parallel_envs));
  std::vector<Transitions> episode(slots, Transitions(space, store, dim));
  GuardedActions expert_guard;  // a wrong action size of the expert is an error, not an overrun
  std::vector<float> labels(slots * static_cast<std::size_t>(dim)), taken(slots * static_cast<std::size_t>(dim));
  std::vector<int> handle(slots, -1);
  std::vector<ObsCopy> pending(slots);
  std::vector<char> expert_flag(slots, 0);
  std::mt19937_64 rng(opt.seed);
  expert.seed(opt.seed);

  RolloutHooks hooks;
  hooks.override_actions = [&](const ObservationBatch& obs, std::span<float> actions, const std::vector<int64_t>&) {
    std::span<const float> expert_actions = expert_guard.act(expert, obs, static_cast<std::size_t>(dim), true);
    const auto n = static_cast<std::size_t>(obs.size());
    for (std::size_t s = 0; s < n; ++s) {
      float* lab = &labels[s * static_cast<std::size_t>(dim)];
      std::memcpy(lab, &expert_actions[s * static_cast<std::size_t>(dim)],
                  sizeof(float) * static_cast<std::size_t>(dim));
      bool use_expert = opt.beta >= 1.0 || (opt.beta > 0 && static_cast<double>(rng() >> 11) * 0x1.0p-53 < opt.beta);
      if (use_expert)
        std::memcpy(&actions[s * static_cast<std::size_t>(dim)], lab, sizeof(float) * static_cast<std::size_t>(dim));
      expert_flag[s] = use_expert;
    }
  };
  hooks.on_action = [&](int slot, int64_t seed, int64_t t, const Observation& obs, std::span<const float> a) {
    const auto s = static_cast<std::size_t>(slot);
    std::span<const float> lab(&labels[s * static_cast<std::size_t>(dim)], static_cast<std::size_t>(dim));
    episode[s].add(obs, lab);
    ++out.steps;
    if (expert_flag[s]) ++out.expert_steps;
    if (opt.writer) {
      if (t == 0) handle[s] = opt.writer->begin_episode(seed);
      pending[s].assign(obs, opt.writer_parts);
      std::copy(a.begin(), a.end(), taken.begin() + static_cast<std::ptrdiff_t>(s * static_cast<std::size_t>(dim)));
    }
  };
  hooks.on_outcome = [&](int slot, int64_t, int64_t, const StepResult& r, const Info&, const Observation& next) {
    const auto s = static_cast<std::size_t>(slot);
    if (opt.writer) {
      opt.writer->add_step(
          handle[s], pending[s].view(),
          std::span<const float>(&labels[s * static_cast<std::size_t>(dim)], static_cast<std::size_t>(dim)), r.reward,
          r.terminated, r.truncated,
          std::span<const float>(&taken[s * static_cast<std::size_t>(dim)], static_cast<std::size_t>(dim)));
    }
    if (r.terminated || r.truncated) {
      if (opt.writer) opt.writer->end_episode(handle[s], next);
      const int64_t begin = out.data.size();
      out.data.append(episode[s]);
      out.episode_rows.emplace_back(begin, out.data.size());
      episode[s] = Transitions(space, store, dim);
    }
  };
  out.episodes = run_episodes(learner, envs, seeds, ro, hooks);
  return out;
}

ShiftResult shift_diagnostic(nn::ActionRegressor& learner, Policy& expert, const EnvFactory& envs,
                             const torch::Tensor& expert_obs, const torch::Tensor& expert_labels,
                             const std::vector<int64_t>& expert_rows, const std::vector<int64_t>& learner_seeds,
                             const MixtureOptions& options) {
  learner.module().eval();
  return shift_diagnostic(learner, expert, envs, action_mse(learner, expert_obs, expert_labels, expert_rows),
                          static_cast<int64_t>(expert_rows.size()), learner_seeds, options);
}

ShiftResult shift_diagnostic(nn::ActionRegressor& learner, Policy& expert, const EnvFactory& envs,
                             double expert_states_loss, int64_t expert_states,
                             const std::vector<int64_t>& learner_seeds, const MixtureOptions& options) {
  ShiftResult r;
  learner.module().eval();
  r.expert_states = expert_states;
  r.expert_states_loss = expert_states_loss;
  if (learner_seeds.empty()) return r;
  MixtureOptions o = options;
  o.beta = 0;
  o.writer = nullptr;
  o.writer_parts.clear();
  auto roll = rollout_labelled(learner, expert, envs, learner_seeds, o);
  auto rows = rows_of(roll.episode_rows);
  r.learner_states = static_cast<int64_t>(rows.size());
  r.learner_states_loss =
      action_mse(learner, obs_tensor(roll.data, learner.observation_part()), label_tensor(roll.data), rows);
  r.learner_episodes = static_cast<int64_t>(roll.episodes.size());
  double sum = 0;
  for (const auto& e : roll.episodes) sum += e.reward;
  r.learner_mean_reward = roll.episodes.empty() ? 0 : sum / static_cast<double>(roll.episodes.size());
  return r;
}

MetricList shift_metrics(const ShiftResult& r) {
  return {{"shift/expert_states_loss", r.expert_states_loss},
          {"shift/learner_states_loss", r.learner_states_loss},
          {"shift/gap", r.learner_states_loss - r.expert_states_loss},
          {"shift/expert_states", static_cast<double>(r.expert_states)},
          {"shift/learner_states", static_cast<double>(r.learner_states)},
          {"shift/learner_mean_reward", r.learner_mean_reward}};
}

int torch_threads(const StageContext& ctx, const std::string& param) {
  int64_t t = ctx.params().has(param) ? ctx.params().get_int(param) : 0;
  return static_cast<int>(t > 0 ? t : std::max(1, ctx.threads()));
}

}  // namespace il::imitation
