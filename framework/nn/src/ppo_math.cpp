#include "il/nn/ppo_math.h"

#include <cmath>

namespace il::nn {

torch::Tensor compute_gae(const torch::Tensor& rewards, const torch::Tensor& values, const torch::Tensor& dones,
                          const torch::Tensor& valid, const torch::Tensor& last_values, double gamma, double lambda) {
  const int64_t T = rewards.size(0), N = rewards.size(1);
  torch::Tensor adv_t = torch::zeros({T, N});
  auto rew = rewards.accessor<float, 2>(), val = values.accessor<float, 2>(), done = dones.accessor<float, 2>();
  auto ok = valid.accessor<bool, 2>();
  auto adv = adv_t.accessor<float, 2>();
  auto lastv = last_values.accessor<float, 1>();
  for (int64_t i = 0; i < N; ++i) {
    double next_value = lastv[i], next_adv = 0;
    for (int64_t t = T - 1; t >= 0; --t) {
      // A reset transition: the step before it ended an episode (done), so whatever follows
      // is cut off by nonterminal = 0 there.
      if (!ok[t][i]) continue;
      double nonterminal = 1.0 - done[t][i];
      double delta = rew[t][i] + gamma * next_value * nonterminal - val[t][i];
      next_adv = delta + gamma * lambda * nonterminal * next_adv;
      next_value = val[t][i];
      adv[t][i] = static_cast<float>(next_adv);
    }
  }
  return adv_t;
}

PpoLoss ppo_loss(const torch::Tensor& log_prob, const torch::Tensor& old_log_prob, torch::Tensor adv,
                 const torch::Tensor& values, const torch::Tensor& old_values, const torch::Tensor& returns,
                 const torch::Tensor& entropy, const PpoLossOptions& o) {
  // SB3 normalises per minibatch, with torch's unbiased std, and skips a minibatch of one.
  if (o.normalize_advantage && adv.size(0) > 1) adv = (adv - adv.mean()) / (adv.std() + 1e-8);
  PpoLoss r;
  torch::Tensor log_ratio = log_prob - old_log_prob;
  torch::Tensor ratio = torch::exp(log_ratio);
  r.pg_loss = -torch::min(adv * ratio, adv * torch::clamp(ratio, 1 - o.clip_range, 1 + o.clip_range)).mean();
  torch::Tensor v_pred =
      o.clip_range_vf > 0 ? old_values + torch::clamp(values - old_values, -o.clip_range_vf, o.clip_range_vf) : values;
  r.value_loss = torch::mse_loss(returns, v_pred);
  r.entropy_loss = -entropy.mean();
  r.loss = r.pg_loss + o.ent_coef * r.entropy_loss + o.vf_coef * r.value_loss;
  torch::NoGradGuard ng;
  // Schulman's low-variance KL estimator, as SB3 logs it and uses it for target_kl.
  r.approx_kl = ((ratio - 1) - log_ratio).mean().item<double>();
  r.clip_fraction = (torch::abs(ratio - 1) > o.clip_range).to(torch::kFloat32).mean().item<double>();
  return r;
}

double explained_variance(const torch::Tensor& y_pred, const torch::Tensor& y) {
  double var_y = y.var(/*unbiased=*/false).item<double>();
  if (var_y == 0) return std::nan("");
  return 1.0 - (y - y_pred).var(false).item<double>() / var_y;
}

}  // namespace il::nn
