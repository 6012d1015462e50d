#include "il/nn/export.h"

#include <torch/script.h>

#include "il/error.h"

namespace il::nn {

static std::string attr_name(std::string n) {
  for (auto& c : n)
    if (c == '.') c = '_';
  return n;
}

void export_torchscript(const TorchPolicy& policy, const std::filesystem::path& file) {
  std::string src = policy.torchscript_forward();
  if (src.empty()) throw Error("policy '" + policy.component().plugin + "' has no TorchScript export");
  torch::jit::Module m("IlPolicy");
  torch::NoGradGuard ng;
  for (const auto& p : policy.module().named_parameters(true))
    m.register_parameter(attr_name(p.key()), p.value().detach().clone().contiguous(), false);
  for (const auto& b : policy.module().named_buffers(true))
    m.register_buffer(attr_name(b.key()), b.value().detach().clone().contiguous());
  m.register_buffer("action_low", policy.action_low().clone());
  m.register_buffer("action_high", policy.action_high().clone());
  try {
    m.define(src);
  } catch (const std::exception& e) {
    throw Error("TorchScript export of '" + policy.component().plugin + "' failed to compile:\n" + src + "\n" +
                e.what());
  }
  m.eval();
  m.save(file.string());
}

}  // namespace il::nn
