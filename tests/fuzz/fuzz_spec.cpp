// fuzz_spec: the spec loader, overrides and validation against the in-tree plugins' schemas
// (what `runner validate SPEC KEY=VALUE...` does). Input: KEY=VALUE overrides, one per line, up
// to a line "%%", then the spec's YAML (no "%%" line: all YAML, no overrides).
// Expected outcomes: a spec, or il::Error (SpecErrors). Invariant: the resolved spec (what a run
// writes as spec.yaml and `runner resume` loads again) validates again and resolves to itself.
// The spec sits in a scratch folder holding files it may include (`include: base.yaml`, a stage
// section `cem.yaml`, `self.yaml` which includes itself), so that composition is reached too.
#include <cstdint>
#include <string>

#include "fuzz_support.h"
#include "il/spec.h"

namespace {
const std::filesystem::path& spec_dir() {
  static const std::filesystem::path d = [] {
    auto dir = il_fuzz::scratch() / "spec";
    il_fuzz::write(dir / "base.yaml",
                   "experiment: base\nenv: {plugin: point_mass, max_steps: 20}\nstages: [train]\n"
                   "train: {plugin: cem, iterations: 1, population: 4, episodes: 1}\n");
    il_fuzz::write(dir / "cem.yaml", "plugin: cem\niterations: 2\n");
    il_fuzz::write(dir / "self.yaml", "include: self.yaml\n");
    return dir;
  }();
  return d;
}
}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  il_fuzz::registry();
  spec_dir();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view in(reinterpret_cast<const char*>(data), size);
  auto parts = il_fuzz::split_parts(in, 2);
  std::vector<std::string> overrides;
  std::string yaml = parts.back();
  if (parts.size() == 2) {
    const std::string& head = parts[0];
    for (std::size_t a = 0; a <= head.size();) {
      auto b = head.find('\n', a);
      if (b == std::string::npos) b = head.size();
      if (b > a) overrides.push_back(head.substr(a, b - a));
      a = b + 1;
    }
  }
  auto& reg = il_fuzz::registry();
  il::ExperimentSpec spec;
  try {
    spec = il::parse_spec(yaml, (spec_dir() / "fuzz.yaml").string(), overrides, reg);
  } catch (const il::Error&) {
    return 0;
  }
  try {
    auto again = il::parse_spec(spec.resolved_yaml, "spec.yaml", {}, reg);
    if (again.resolved_yaml != spec.resolved_yaml)
      il_fuzz::fail("the resolved spec resolves differently:\n--- first\n" + spec.resolved_yaml + "--- again\n" +
                    again.resolved_yaml);
  } catch (const il::Error& e) {
    il_fuzz::fail(std::string("the resolved spec does not validate: ") + e.what() + "\n--- resolved\n" +
                  spec.resolved_yaml);
  }
  return 0;
}
