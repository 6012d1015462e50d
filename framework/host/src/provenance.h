// run.json: which code, machine and command produced a run directory. Internal to the host.
#pragma once
#include <filesystem>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

#include "sysinfo.h"  // utc_now, host_name, sha256 (il_sdk)

namespace il {

struct ExperimentSpec;
class PluginRegistry;

namespace detail {

namespace fs = std::filesystem;

// Written atomically when the run starts (outcome "running") and again by finish(). A resumed
// run keeps the earlier invocations' records under "earlier".
class RunRecord {
 public:
  RunRecord(const fs::path& run_dir, const ExperimentSpec& spec, int threads, PluginRegistry& registry, bool resume);
  // outcome: "completed", "failed" or "interrupted"; error: the failure's message.
  void finish(const std::string& outcome, const std::string& error = "");
  const nlohmann::json& record() const { return j_; }

 private:
  void refresh_loaded();  // libraries and plugins mapped into the process
  fs::path path_;
  PluginRegistry* registry_;
  nlohmann::json j_;
};

}  // namespace detail
}  // namespace il
