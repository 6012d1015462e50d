// Inference through a torch::nn::Linear with its weight packed once, giving the bits torch's own
// linear gives, for the small batches of rollouts and evaluations.
//
// Why: at batch 8, torch's linear (OpenBLAS sgemm) re-packs the whole weight on every call; for
// the `cnn` policy's Linear(4096, 256) that is ~400 us of a ~1 ms forward (41 GFLOP/s).
// Why the bits hold: the OpenBLAS Haswell kernels the runner pins (docs/libtorch.md) compute each
// output as the bias plus, for each block of 320 inputs, a fused multiply-add chain over the block
// in input order. The packed kernel does the same sums in the same order (vector width changes
// only which outputs are computed together). OpenBLAS's micro-kernels split that chain for some
// shapes and thread counts, so every (batch, inputs, outputs, bias, threads) is first checked
// against torch on random data; where the bits differ, or the CPU lacks AVX2/FMA, torch computes
// the layer as before. Results never change: only the time does.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "il/nn/runtime.h"

namespace il::nn {

class IL_NN_API PackedLinear {
 public:
  // layer(x) for a 2-D float x when autograd is off and the shape is verified; otherwise exactly
  // layer->forward(x). The weight is re-packed when its storage or version changes (an optimiser
  // step, a load).
  torch::Tensor operator()(torch::nn::LinearImpl& layer, const torch::Tensor& x);

  // Whether the packed kernel gives torch's bits for this shape with the current thread count
  // (checked once per shape, then remembered for the process).
  static bool verified(int64_t batch, int64_t in, int64_t out, bool bias);
  // The kernels this CPU runs, preferred first ("avx512", "avx2"; IL_PACKED_LINEAR=0: none,
  // =avx2: the AVX2 one only), and one kernel's check, uncached (for tests and measurements).
  static std::vector<std::string> kernels();
  static bool matches_torch(const std::string& kernel, int64_t batch, int64_t in, int64_t out, bool bias);

 private:
  const void* packed_of_ = nullptr;  // the weight's storage, version and shape when it was packed
  int64_t version_ = -1, in_ = 0, out_ = 0;
  std::vector<float> packed_;
};

}  // namespace il::nn
