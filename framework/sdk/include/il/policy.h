// The policy interface: maps a batch of observations to actions. A policy consumes one named
// observation part and writes actions already mapped into the env's action bounds.
#pragma once
#include <filesystem>
#include <span>
#include <string>
#include <vector>

#include "il/observation.h"
#include "il/plugin.h"

namespace il {

class Policy : public PluginObject {
 public:
  // The observation part this policy reads ("state", "pixels", ...).
  virtual std::string observation_part() const = 0;
  // obs holds n observations; actions has n * action_dim floats. deterministic = the mean /
  // greedy action (evaluation); otherwise sample.
  virtual void act(const ObservationBatch& obs, std::span<float> actions, bool deterministic) = 0;
  virtual void seed(uint64_t seed) { (void)seed; }
  // Trainable policies store their weights in a checkpoint directory; the framework writes the
  // plugin name and parameters beside them (checkpoint.h). Scripted policies have nothing to save.
  virtual void save(const std::filesystem::path& dir) const { (void)dir; }
  virtual void load(const std::filesystem::path& dir) { (void)dir; }
  // A flat parameter vector, for black-box optimisers (CEM, ES). Empty: not supported.
  virtual std::vector<double> parameters() const { return {}; }
  virtual void set_parameters(const std::vector<double>& p);
};

}  // namespace il
