// The sweep manifest: <sweep_dir>/sweep.json, read-modify-written under an flock so that array
// tasks on other nodes can record their trials in it; and what a trial's run directory tells.
#pragma once
#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>

namespace il {

namespace fs = std::filesystem;

nlohmann::json read_manifest(const fs::path& sweep_dir);
void update_manifest(const fs::path& sweep_dir, const std::function<void(nlohmann::json&)>& fn);
// The manifest's record of trial `index`, or nullptr.
nlohmann::json* find_trial(nlohmann::json& manifest, int index);
// "done" when the trial's run directory holds a finished run of every stage in its spec.yaml.
bool trial_run_complete(const fs::path& run_dir);
// A dotted path ("stages.<stage>.mean_reward") into a summary.json; null if absent or empty.
nlohmann::json objective_value(const nlohmann::json& summary, const std::string& path);

}  // namespace il
