// N copies of an environment stepped in parallel on a thread pool, with batched observation
// buffers (one [N, ...] array per part, written in place: no allocation per step).
//
// Autoreset follows Gymnasium 1.x's default, NEXT_STEP: when copy i ends an episode (terminated
// or truncated) at step t, step t returns that episode's final observation; the next step()
// ignores copy i's action, resets it and returns the first observation of the new episode with
// reward 0, terminated = truncated = false and was_reset(i) = true. Learners must drop those
// "reset transitions" (CleanRL and SB3-on-Gymnasium-1.x do the same).
//
// The first reset(seed) seeds copy i with seed + i; autoresets continue each copy's own random
// stream (reset without a seed), so results depend only on the seed, never on thread timing.
#pragma once
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "il/env.h"
#include "il/factory.h"
#include "il/threadpool.h"

namespace il {

struct EpisodeStats {
  int env = 0;
  double reward = 0;
  int64_t length = 0;
  bool terminated = false;
  std::vector<std::pair<std::string, double>> final_info;
};

class VecEnv {
 public:
  // parts: observation parts to produce (empty: all).
  VecEnv(const EnvFactory& factory, int n, int threads, const std::vector<std::string>& parts = {});
  VecEnv(std::vector<std::shared_ptr<Env>> envs, int threads, const std::vector<std::string>& parts = {});

  int size() const { return static_cast<int>(envs_.size()); }
  const ObservationSpace& observation_space() const { return obs_.space(); }
  const ActionSpace& action_space() const { return envs_[0]->action_space(); }

  void reset(uint64_t seed);
  // Resets every copy: seeds[i] re-seeds copy i, nullopt continues its random stream (Python's
  // reset(seed=[...]) / reset(seed=None)). seeds.size() must equal size().
  void reset(const std::vector<std::optional<uint64_t>>& seeds);
  // actions: size() * action_dim floats.
  void step(std::span<const float> actions);

  const ObservationBatch& observations() const { return obs_; }
  ObservationBatch& observations() { return obs_; }
  const std::vector<double>& rewards() const { return rewards_; }
  bool terminated(int i) const { return terminated_[i] != 0; }
  bool truncated(int i) const { return truncated_[i] != 0; }
  bool was_reset(int i) const { return was_reset_[i] != 0; }
  const Info& info(int i) const { return infos_[i]; }
  Env& env(int i) { return *envs_[i]; }
  // Episodes finished since the last call (like Gymnasium's RecordEpisodeStatistics).
  std::vector<EpisodeStats> take_finished();

 private:
  void init(const std::vector<std::string>& parts, int threads);
  std::vector<std::shared_ptr<Env>> envs_;
  ObservationBatch obs_;
  std::vector<double> rewards_;
  std::vector<uint8_t> terminated_, truncated_, was_reset_, needs_reset_;
  std::vector<Info> infos_;
  std::vector<double> ep_reward_;
  std::vector<int64_t> ep_length_;
  std::vector<EpisodeStats> finished_;
  std::unique_ptr<ThreadPool> pool_;
};

}  // namespace il
