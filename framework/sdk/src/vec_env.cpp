#include "il/vec_env.h"

namespace il {

VecEnv::VecEnv(const EnvFactory& factory, int n, int threads, const std::vector<std::string>& parts) {
  if (n < 1) throw Error("a vector env needs at least one copy, got " + std::to_string(n));
  for (int i = 0; i < n; ++i) envs_.push_back(factory.make());
  init(parts, threads);
}

VecEnv::VecEnv(std::vector<std::shared_ptr<Env>> envs, int threads, const std::vector<std::string>& parts)
    : envs_(std::move(envs)) {
  if (envs_.empty()) throw Error("a vector env needs at least one copy");
  init(parts, threads);
}

void VecEnv::init(const std::vector<std::string>& parts, int threads) {
  const auto n = envs_.size();
  for (const auto& p : parts) envs_[0]->observation_space().at(p);  // unknown part: clear error
  for (auto& e : envs_)
    if (!parts.empty()) e->request_parts(parts);
  obs_ = ObservationBatch(envs_[0]->observation_space(), static_cast<int64_t>(n));
  rewards_.assign(n, 0);
  terminated_.assign(n, 0);
  truncated_.assign(n, 0);
  was_reset_.assign(n, 0);
  needs_reset_.assign(n, 0);
  infos_.assign(n, Info());
  ep_reward_.assign(n, 0);
  ep_length_.assign(n, 0);
  pool_ = std::make_unique<ThreadPool>(std::max(1, std::min<int>(threads, static_cast<int>(n))));
}

void VecEnv::reset(uint64_t seed) {
  pool_->parallel_for(size(), [&](int64_t i) {
    infos_[i].clear();
    envs_[i]->reset(seed + static_cast<uint64_t>(i), obs_.at(i), infos_[i]);
    rewards_[i] = 0;
    terminated_[i] = truncated_[i] = needs_reset_[i] = 0;
    was_reset_[i] = 1;
    ep_reward_[i] = 0;
    ep_length_[i] = 0;
  });
}

void VecEnv::reset(const std::vector<std::optional<uint64_t>>& seeds) {
  if (seeds.size() != envs_.size())
    throw Error("vector env reset: " + std::to_string(seeds.size()) + " seeds for " + std::to_string(size()) +
                " copies");
  pool_->parallel_for(size(), [&](int64_t i) {
    infos_[i].clear();
    envs_[i]->reset(seeds[i], obs_.at(i), infos_[i]);
    rewards_[i] = 0;
    terminated_[i] = truncated_[i] = needs_reset_[i] = 0;
    was_reset_[i] = 1;
    ep_reward_[i] = 0;
    ep_length_[i] = 0;
  });
}

void VecEnv::step(std::span<const float> actions) {
  const auto dim = static_cast<std::size_t>(action_space().dim());
  if (actions.size() != dim * envs_.size())
    throw Error("vector env step: " + std::to_string(actions.size()) + " action values for " + std::to_string(size()) +
                " copies of dimension " + std::to_string(dim));
  pool_->parallel_for(size(), [&](int64_t i) {
    infos_[i].clear();
    if (needs_reset_[i]) {
      envs_[i]->reset(std::nullopt, obs_.at(i), infos_[i]);
      rewards_[i] = 0;
      terminated_[i] = truncated_[i] = needs_reset_[i] = 0;
      was_reset_[i] = 1;
      return;
    }
    StepResult r = envs_[i]->step(actions.subspan(static_cast<std::size_t>(i) * dim, dim), obs_.at(i), infos_[i]);
    rewards_[i] = r.reward;
    terminated_[i] = r.terminated;
    truncated_[i] = r.truncated;
    was_reset_[i] = 0;
    needs_reset_[i] = r.terminated || r.truncated;
  });
  for (int i = 0; i < size(); ++i) {
    if (was_reset_[i]) continue;
    ep_reward_[i] += rewards_[i];
    ++ep_length_[i];
    if (needs_reset_[i]) {
      finished_.push_back({i, ep_reward_[i], ep_length_[i], terminated_[i] != 0, infos_[i].items()});
      ep_reward_[i] = 0;
      ep_length_[i] = 0;
    }
  }
}

std::vector<EpisodeStats> VecEnv::take_finished() {
  std::vector<EpisodeStats> out;
  out.swap(finished_);
  return out;
}

}  // namespace il
