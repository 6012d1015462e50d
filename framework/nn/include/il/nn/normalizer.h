// Running mean and variance (SB3 common/running_mean_std.py, Chan et al.'s parallel update), as a
// module whose buffers are saved with the model it belongs to.
#pragma once
#include "il/nn/runtime.h"

namespace il::nn {

struct IL_NN_API RunningMeanStdImpl : torch::nn::Module {
  // shape: of one sample ({} for a scalar). SB3 starts count at epsilon = 1e-4, var at 1.
  explicit RunningMeanStdImpl(std::vector<int64_t> shape = {}, double epsilon = 1e-4);
  // x: [N, *shape]; statistics kept in float64 like numpy.
  void update(const torch::Tensor& x);
  // clip((x - mean) / sqrt(var + eps), -clip, clip) in x's dtype (SB3 VecNormalize).
  torch::Tensor normalize(const torch::Tensor& x, double clip = 10.0, double eps = 1e-8) const;
  torch::Tensor mean, var, count;  // float64 buffers; count is a scalar
};
TORCH_MODULE(RunningMeanStd);

}  // namespace il::nn
