// fuzz_policy_json: the checkpoint loader without torch. The input's first part (up to a line
// "%%") is a checkpoint's policy.json, the rest the linear policy's weights file (linear.json);
// il::load_policy reads them (format tag, spaces, the policy component validated against the
// plugin's schema, the plugin's load()). The whole input is also given to spaces_from_json,
// whose result must survive spaces_to_json -> spaces_from_json unchanged.
// Expected outcomes: a policy or il::Error.
#include <cstdint>

#include "fuzz_support.h"
#include "il/checkpoint.h"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  il_fuzz::registry();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view in(reinterpret_cast<const char*>(data), size);
  // spaces_from_json on the whole input, and its round trip.
  il::ObservationSpace obs;
  il::ActionSpace act;
  bool parsed = false;
  try {
    il::spaces_from_json(std::string(in), obs, act);
    parsed = true;
  } catch (const il::Error&) {}
  if (parsed) {
    const std::string once = il::spaces_to_json(obs, act);
    il::ObservationSpace obs2;
    il::ActionSpace act2;
    try {
      il::spaces_from_json(once, obs2, act2);
    } catch (const il::Error& e) {
      il_fuzz::fail(std::string("spaces_to_json output is refused by spaces_from_json: ") + e.what() + "\n" + once);
    }
    if (il::spaces_to_json(obs2, act2) != once || obs2.str() != obs.str() || act2.str() != act.str())
      il_fuzz::fail("spaces do not round-trip:\n" + once + "\n" + il::spaces_to_json(obs2, act2));
  }

  // The checkpoint directory.
  auto parts = il_fuzz::split_parts(in, 2);
  const auto dir = il_fuzz::fresh_scratch() / "policy";
  il_fuzz::write(dir / "policy.json", parts[0]);
  if (parts.size() == 2) il_fuzz::write(dir / "linear.json", parts[1]);
  try {
    auto policy = il::load_policy(dir, il_fuzz::registry());
    (void)policy;
  } catch (const il::Error&) {}
  return 0;
}
