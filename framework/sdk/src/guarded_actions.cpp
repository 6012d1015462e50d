// The action buffer between the framework and a policy: a policy is a plugin that writes raw
// floats, so its writes are checked against the env's action size before anything reads them.
#include <algorithm>
#include <bit>
#include <cstdint>

#include "il/rollout.h"

namespace il {

namespace {

// A NaN with a payload no arithmetic produces: a value still holding it was not written.
const float kUnwritten = std::bit_cast<float>(uint32_t{0x7fa5a5a5});
bool unwritten(float v) { return std::bit_cast<uint32_t>(v) == 0x7fa5a5a5u; }

}  // namespace

std::span<float> GuardedActions::act(Policy& policy, const ObservationBatch& obs, std::size_t dim, bool deterministic) {
  const std::size_t n = static_cast<std::size_t>(obs.size()) * dim;
  // The guard holds 3x the expected values (at least 64): a policy that believes the env's action
  // has up to 4x its real size still writes inside this buffer.
  const std::size_t guard = std::max<std::size_t>(3 * n, 64);
  buf_.assign(n + guard, kUnwritten);
  policy.act(obs, std::span<float>(buf_.data(), n), deterministic);
  // Built only for an error: act() runs every step.
  const auto who = [&] { return "policy '" + policy.component().plugin + "'"; };
  auto past =
      std::find_if(buf_.begin() + static_cast<std::ptrdiff_t>(n), buf_.end(), [](float v) { return !unwritten(v); });
  if (past != buf_.end()) {
    std::size_t last = n;
    for (std::size_t i = n; i < buf_.size(); ++i)
      if (!unwritten(buf_[i])) last = i + 1;
    throw Error(who() + " wrote " + (last == buf_.size() ? "at least " : "") + std::to_string(last) +
                " action values for " + std::to_string(obs.size()) + " observation(s); the env's action has " +
                std::to_string(dim) + " value(s) per observation (" + std::to_string(n) +
                " in all): the policy does not fit this env's action space");
  }
  auto missing = std::find_if(buf_.begin(), buf_.begin() + static_cast<std::ptrdiff_t>(n), unwritten);
  if (missing != buf_.begin() + static_cast<std::ptrdiff_t>(n)) {
    auto i = static_cast<std::size_t>(missing - buf_.begin());
    throw Error(who() + " left action value " + std::to_string(i % dim) + " of observation " + std::to_string(i / dim) +
                " unwritten; the env's action has " + std::to_string(dim) +
                " value(s) per observation: the policy does not fit this env's action space");
  }
  return {buf_.data(), n};
}

}  // namespace il
