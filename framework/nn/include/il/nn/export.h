// TorchScript export: a trained TorchPolicy becomes a self-contained .pt file that Python's
// torch.jit.load (and C++ torch::jit::load) runs: module.forward(obs) -> deterministic action.
// libtorch C++ cannot script a C++ module, so each policy writes the TorchScript source of its
// forward pass (TorchPolicy::torchscript_forward); the exporter registers the trained parameters
// and buffers on a torch::jit::Module, compiles the source with Module::define and saves it.
#pragma once
#include <filesystem>

#include "il/nn/torch_policy.h"

namespace il::nn {

// Throws il::Error when the policy has no TorchScript forward.
IL_NN_API void export_torchscript(const TorchPolicy& policy, const std::filesystem::path& file);

}  // namespace il::nn
