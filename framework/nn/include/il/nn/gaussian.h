// Diagonal Gaussian with a state-independent log standard deviation (SB3 DiagGaussianDistribution).
#pragma once
#include "il/nn/runtime.h"

namespace il::nn {

struct IL_NN_API DiagGaussian {
  torch::Tensor mean;     // [N, d]
  torch::Tensor log_std;  // [d] (broadcast over the batch)

  // Sum over dimensions of log N(x; mean, std^2): [N].
  torch::Tensor log_prob(const torch::Tensor& x) const;
  // Sum over dimensions of 0.5 + 0.5 log(2 pi) + log_std, one value per row: [N].
  torch::Tensor entropy() const;
  // mean + std * eps, eps ~ N(0, 1) from `gen` (undefined: the global generator).
  torch::Tensor sample(c10::optional<at::Generator> gen = c10::nullopt) const;
};

}  // namespace il::nn
