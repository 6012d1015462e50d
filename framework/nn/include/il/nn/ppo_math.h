// The two pieces of PPO worth testing alone: GAE over a rollout with NEXT_STEP reset transitions,
// and SB3's PPO loss for one minibatch.
#pragma once
#include "il/nn/runtime.h"

namespace il::nn {

// Generalised advantage estimation (Schulman et al. 2016) over a [T, N] rollout, per copy,
// backwards. rewards, values, dones (1 = terminated or truncated at that step), float32; valid
// (bool) is false for reset transitions, which are skipped (their advantage stays 0).
// last_values [N] = V(observation after the last step). Truncated episodes must already carry
// reward += gamma * V(final observation) (SB3), since done stops the bootstrap.
// Returns advantages [T, N]; returns = advantages + values.
IL_NN_API torch::Tensor compute_gae(const torch::Tensor& rewards, const torch::Tensor& values,
                                    const torch::Tensor& dones, const torch::Tensor& valid,
                                    const torch::Tensor& last_values, double gamma, double lambda);

struct PpoLossOptions {
  double clip_range = 0.2;
  double clip_range_vf = 0;  // 0: no value clipping
  double ent_coef = 0, vf_coef = 0.5;
  bool normalize_advantage = true;
};
struct PpoLoss {
  torch::Tensor loss, pg_loss, value_loss, entropy_loss;
  double approx_kl = 0, clip_fraction = 0;
};
// SB3 PPO.train for one minibatch: clipped surrogate on (per-minibatch normalised) advantages,
// MSE value loss against the returns (optionally clipped around the old values), entropy loss
// -mean(entropy), loss = pg + ent_coef * entropy_loss + vf_coef * value_loss. approx_kl is
// mean((ratio - 1) - log ratio).
IL_NN_API PpoLoss ppo_loss(const torch::Tensor& log_prob, const torch::Tensor& old_log_prob, torch::Tensor advantages,
                           const torch::Tensor& values, const torch::Tensor& old_values, const torch::Tensor& returns,
                           const torch::Tensor& entropy, const PpoLossOptions& o);

// 1 - Var[y - y_pred] / Var[y] (SB3 explained_variance; NaN when Var[y] = 0).
IL_NN_API double explained_variance(const torch::Tensor& y_pred, const torch::Tensor& y);

}  // namespace il::nn
