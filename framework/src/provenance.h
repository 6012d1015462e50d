// run.json: which code, machine and command produced a run directory. Internal to il_core.
#pragma once
#include <filesystem>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

namespace il {

struct ExperimentSpec;
class PluginRegistry;

namespace detail {

namespace fs = std::filesystem;

std::string utc_now();    // "2026-12-16T20:00:00Z"
std::string host_name();  // gethostname(), "unknown" when it fails

std::string sha256_hex(std::string_view data);
std::string sha256_file(const fs::path& file);  // throws il::Error naming the file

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
