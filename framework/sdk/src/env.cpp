#include "il/env.h"

#include <cmath>

#include "il/error.h"
#include "il/policy.h"

namespace il {

PluginObject::~PluginObject() = default;

void Policy::set_parameters(const std::vector<double>&) {
  throw Error("policy '" + component().plugin + "' has no flat parameter vector");
}

void Info::set(const std::string& key, double v) {
  for (auto& kv : items_)
    if (kv.first == key) {
      kv.second = v;
      return;
    }
  items_.emplace_back(key, v);
}

std::optional<double> Info::get(const std::string& key) const {
  for (const auto& kv : items_)
    if (kv.first == key) return kv.second;
  return std::nullopt;
}

void check_action(const ActionSpace& space, std::span<const float> action, const std::string& env_name) {
  auto dim = static_cast<std::size_t>(space.dim());
  if (action.size() != dim)
    throw Error(env_name + ": action has " + std::to_string(action.size()) + " values, expected " +
                std::to_string(dim) + " for " + space.str());
  for (std::size_t i = 0; i < action.size(); ++i)
    if (!std::isfinite(action[i]))
      throw Error(env_name + ": action[" + std::to_string(i) + "] is " + std::to_string(action[i]) +
                  ", expected a finite number");
  if (space.discrete) {
    float a = action[0];
    if (a != std::floor(a) || a < 0 || a >= static_cast<float>(space.n))
      throw Error(env_name + ": invalid discrete action " + std::to_string(a) + ", expected an integer in [0, " +
                  std::to_string(space.n) + ")");
  }
}

}  // namespace il
