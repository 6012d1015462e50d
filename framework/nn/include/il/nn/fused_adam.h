// Adam in one pass over each parameter, with the bits of torch::optim::Adam (libtorch 1.13).
//
// Why: torch's Adam step is eight tensor ops per parameter (mul_, add_, mul_, addcmul_, sqrt,
// div, add_, addcdiv_), each a pass over memory; for the `cnn` policy's 1.05 M-weight linear
// layer that is ~80 MB of traffic a step. The fused loop reads each of the parameter, its
// gradient and the two moments once and writes three back (~28 MB).
// Why the bits hold: the loop does the same float operations in the same order (the scalars cast
// to float as ATen casts them; add_ with alpha is a fused multiply-add in ATen's vector kernel,
// and so here). Whether ATen's addcmul_ is fused depends on how libtorch was compiled, so each
// parameter size is first checked against torch's op sequence on random data over a few steps,
// for both variants; a size neither matches runs torch's op sequence itself.
#pragma once
#include <cstdint>
#include <vector>

#include "il/nn/runtime.h"

namespace il::nn {

class IL_NN_API FusedAdam {
 public:
  // torch::optim::Adam's defaults: betas (0.9, 0.999), eps 1e-8, no weight decay, no amsgrad.
  explicit FusedAdam(std::vector<torch::Tensor> params, double lr, double beta1 = 0.9, double beta2 = 0.999,
                     double eps = 1e-8);
  // torch 1.13's Optimizer::zero_grad: the defined gradients detached and zeroed (kept, not freed).
  void zero_grad();
  void step();
  // How many parameters take the fused loop (the others: torch's op sequence). For tests.
  int fused_parameters() const;

 private:
  struct State {
    torch::Tensor exp_avg, exp_avg_sq;
    int64_t step = 0;
    int variant = -1;  // -1: torch's op sequence, 0: addcmul_ unfused, 1: fused
  };
  void step_ops(torch::Tensor& p, const torch::Tensor& grad, State& s) const;
  std::vector<torch::Tensor> params_;
  std::vector<State> state_;
  double lr_, beta1_, beta2_, eps_;
};

}  // namespace il::nn
