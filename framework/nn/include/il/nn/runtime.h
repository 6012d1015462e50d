// libtorch runtime set-up and zero-copy tensors over observation batches. Includes torch: only
// torch users include il/nn headers (il_sdk's headers never include torch).
#pragma once
#include <torch/torch.h>

#include <string>

#include "il/observation.h"
#include "il/spaces.h"

#define IL_NN_API __attribute__((visibility("default")))

namespace il::nn {

// The measured fast configuration on the project's 2-core machines (docs/libtorch.md):
// oneDNN on (convolutions ~3x faster than without), an explicit intra-op thread count (libtorch
// defaults to 1 here). threads <= 0: 1. Idempotent; later calls change the thread count.
IL_NN_API void configure_torch(int threads);
// The thread count configure_torch set, or 0 if it was never called.
IL_NN_API int configured_threads();
// Configures with the stage's threads (il::compute_threads) unless configure_torch was called in
// this stage already (a trainer's torch_threads): what torch policies call when they are created,
// so an evaluation runs with its own stage's thread count, not with whatever an earlier stage of
// the process left (results differ in their last bits between thread counts).
IL_NN_API void configure_torch_default();
// The threads that il_nn's own at::parallel_for loops (the packed linear layer, the fused Adam step)
// run on at the current thread count: 1 when il_nn was built without OpenMP, where ATen runs them
// serially. For tests and diagnostics.
IL_NN_API int parallel_for_threads();

// Part `part` of a batch as a tensor [N, *shape] (uint8 or float32) that aliases the batch's
// buffer: no copy. The batch must outlive the tensor and not be written meanwhile.
IL_NN_API torch::Tensor part_tensor(const ObservationBatch& batch, const std::string& part);
IL_NN_API torch::Tensor part_tensor(const ObservationBatch& batch, int part);
// NHWC uint8 images [N, H, W, C] -> NCHW float in [0, 1]. The permute makes the NCHW-shaped view
// channels_last in memory, which is what oneDNN wants, so channels_last costs no copy; with
// channels_last = false the result is made contiguous NCHW.
IL_NN_API torch::Tensor images_to_float(const torch::Tensor& nhwc_u8, bool channels_last);
// Converts a module's 4-D parameters (conv weights) to channels_last in place. There is no
// Module::to(MemoryFormat) in libtorch 1.13 C++.
IL_NN_API void to_channels_last(torch::nn::Module& m);

// A Box's bounds as float tensors [numel].
IL_NN_API torch::Tensor box_low(const Box& b);
IL_NN_API torch::Tensor box_high(const Box& b);

// SB3's orthogonal initialisation of a Linear/Conv2d: orthogonal weight with `gain`, zero bias.
IL_NN_API void orthogonal_init(torch::nn::Module& layer, double gain);

// An MLP as a Sequential: Linear(in, h0), act, Linear(h0, h1), act, ... ("tanh" or "relu").
// Empty hidden: an empty Sequential (identity).
IL_NN_API torch::nn::Sequential make_mlp(int64_t in, const std::vector<int64_t>& hidden, const std::string& activation);

}  // namespace il::nn
