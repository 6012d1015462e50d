// torchscript_export CHECKPOINT OUT.pt: writes a policy checkpoint as TorchScript, runnable from
// Python with torch.jit.load(OUT.pt)(obs) -> deterministic actions (obs: [N, *shape] tensor of the
// policy's observation part, uint8 for pixels, float32 for state).
#include <iostream>

#include "il/checkpoint.h"
#include "il/nn/export.h"
#include "il/registry.h"

int main(int argc, char** argv) {
  if (argc != 3) {
    std::cerr << "usage: torchscript_export CHECKPOINT_DIR OUT.pt\n";
    return 2;
  }
  try {
    il::PluginRegistry registry(il::PluginRegistry::default_search_path());
    auto policy = il::load_policy(argv[1], registry);
    auto* tp = dynamic_cast<il::nn::TorchPolicy*>(policy.get());
    if (!tp)
      throw il::Error(std::string(argv[1]) + ": policy '" + policy->component().plugin + "' is not a torch policy");
    il::nn::export_torchscript(*tp, argv[2]);
    std::cout << "wrote " << argv[2] << " (observation part '" << tp->observation_part() << "')\n";
  } catch (const std::exception& e) {
    std::cerr << "torchscript_export: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
