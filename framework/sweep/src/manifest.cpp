// The manifest (sweep.json under an flock) and what a trial's run directory tells.
#include "il/sweep/manifest.h"

#include <yaml-cpp/yaml.h>

#include <sstream>

#include "file_lock.h"
#include "il/error.h"
#include "il/files.h"
#include "provenance.h"

namespace il {

using nlohmann::json;
using sweep_detail::FileLock;

json* find_trial(json& m, int index) {
  for (auto& t : m["trials"])
    if (t.value("index", -1) == index) return &t;
  return nullptr;
}

json read_manifest(const fs::path& sweep_dir) {
  fs::path p = sweep_dir / "sweep.json";
  if (!entry_exists(p)) throw Error(sweep_dir.string() + ": not a sweep directory (no sweep.json)");
  try {
    return json::parse(read_file(p));
  } catch (const json::exception& e) {
    throw Error(p.string() + ": corrupt manifest: " + e.what());
  }
}

void update_manifest(const fs::path& sweep_dir, const std::function<void(json&)>& fn) {
  FileLock lock(sweep_dir / ".manifest.lock");
  json m = fs::exists(sweep_dir / "sweep.json") ? read_manifest(sweep_dir) : json::object();
  fn(m);
  m["updated"] = detail::utc_now();
  write_file_atomic(sweep_dir / "sweep.json", m.dump(2) + "\n");
}

bool trial_run_complete(const fs::path& run_dir) {
  if (!fs::is_regular_file(run_dir / "state.json") || !fs::is_regular_file(run_dir / "spec.yaml")) return false;
  try {
    json state = json::parse(read_file(run_dir / "state.json"));
    YAML::Node spec = YAML::LoadFile((run_dir / "spec.yaml").string());
    YAML::Node stages = spec["stages"];
    if (!stages || !stages.IsSequence() || stages.size() == 0) return false;
    for (const auto& s : stages) {
      auto name = s.as<std::string>();
      if (!state["stages"].contains(name) || state["stages"][name].value("status", "") != "done") return false;
    }
    return true;
  } catch (...) {
    return false;
  }
}

json objective_value(const json& summary, const std::string& path) {
  if (path.empty()) return nullptr;  // no objective: no trial has a value
  const json* cur = &summary;
  std::stringstream ss(path);
  std::string part;
  while (std::getline(ss, part, '.')) {
    if (!cur->is_object() || !cur->contains(part)) return nullptr;
    cur = &(*cur)[part];
  }
  return *cur;
}

}  // namespace il
