// Policy checkpoints. A checkpoint is a directory holding `policy.json` (format tag, the policy
// plugin and its parameters, the spaces it acts in) and whatever files the policy's save()
// writes. It is written to a temporary directory and renamed into place, so it is either
// complete or absent.
#pragma once
#include <filesystem>
#include <memory>

#include "il/policy.h"
#include "il/spaces.h"

namespace il {

class PluginFactory;

void save_policy(const Policy& policy, const std::filesystem::path& dir, const ObservationSpace& obs,
                 const ActionSpace& act);
// Recreates the policy plugin with its saved parameters and loads its weights; errors (missing
// or foreign directory, corrupt file, unknown plugin) name the path.
std::shared_ptr<Policy> load_policy(const std::filesystem::path& dir, PluginFactory& plugins);
bool is_policy_checkpoint(const std::filesystem::path& dir);

// Space (de)serialisation as JSON text, shared with datasets.
std::string spaces_to_json(const ObservationSpace& obs, const ActionSpace& act);
void spaces_from_json(const std::string& json, ObservationSpace& obs, ActionSpace& act);

}  // namespace il
