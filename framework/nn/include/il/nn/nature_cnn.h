// The convolution stack of the DQN "Nature" CNN (Mnih et al. 2015), used both by SB3's NatureCNN
// and by the tutorial's BC network: Conv(C,32,8,s4)+ReLU, Conv(32,64,4,s2)+ReLU,
// Conv(64,64,3,s1)+ReLU, Flatten. Header-only: included by the two conv policy plugins.
#pragma once
#include <string>

#include "il/nn/runtime.h"

namespace il::nn {

inline torch::nn::Sequential nature_cnn_convs(int64_t in_channels) {
  using torch::nn::Conv2dOptions;
  return torch::nn::Sequential(torch::nn::Conv2d(Conv2dOptions(in_channels, 32, 8).stride(4)), torch::nn::ReLU(),
                               torch::nn::Conv2d(Conv2dOptions(32, 64, 4).stride(2)), torch::nn::ReLU(),
                               torch::nn::Conv2d(Conv2dOptions(64, 64, 3).stride(1)), torch::nn::ReLU(),
                               torch::nn::Flatten());
}

// Flattened feature count of the stack for an H x W input.
inline int64_t nature_cnn_features(int64_t h, int64_t w) {
  auto out = [](int64_t n, int64_t k, int64_t s) { return (n - k) / s + 1; };
  return 64 * out(out(out(h, 8, 4), 4, 2), 3, 1) * out(out(out(w, 8, 4), 4, 2), 3, 1);
}

// TorchScript lines turning `obs` (uint8 NHWC) into the flattened features `x`; `prefix` is the
// Sequential's attribute prefix ("cnn_" for parameters named cnn.0.weight ...).
inline std::string nature_cnn_torchscript(const std::string& prefix) {
  std::string s = "    x = obs.permute([0, 3, 1, 2]).float() / 255.0\n";
  const char* strides[] = {"4", "2", "1"};
  for (int i = 0; i < 3; ++i) {
    std::string n = prefix + std::to_string(2 * i);
    s += "    x = torch.relu(torch.conv2d(x, self." + n + "_weight, self." + n + "_bias, [" + strides[i] + ", " +
         strides[i] + "]))\n";
  }
  return s + "    x = x.flatten(1)\n";
}

}  // namespace il::nn
