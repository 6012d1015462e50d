#include "provenance.h"

#include <unistd.h>

#include <array>
#include <cstdlib>
#include <ctime>
#include <fstream>
#include <map>
#include <set>

#include "il/error.h"
#include "il/files.h"
#include "il/plugin.h"
#include "il/registry.h"
#include "il/spec.h"
#include "il/threadpool.h"
#include "log_sinks.h"

#ifndef IL_VERSION
#define IL_VERSION "unknown"
#endif
#ifndef IL_GIT_COMMIT
#define IL_GIT_COMMIT "unknown"
#endif

namespace il::detail {

using nlohmann::json;

namespace {

// argv as the kernel holds it: the same for the runner, a sweep's trial processes and embedders.
std::vector<std::string> command_line() {
  std::ifstream in("/proc/self/cmdline", std::ios::binary);
  std::vector<std::string> args;
  for (std::string a; std::getline(in, a, '\0');) args.push_back(a);
  return args;
}

std::string cpu_model() {
  std::ifstream in("/proc/cpuinfo");
  for (std::string line; std::getline(in, line);) {
    auto colon = line.find(':');
    if (line.rfind("model name", 0) != 0 || colon == std::string::npos) continue;
    auto start = line.find_first_not_of(" \t", colon + 1);
    return start == std::string::npos ? "unknown" : line.substr(start);
  }
  return "unknown";
}

// The shared objects mapped into the process (/proc/self/maps), by resolved path: their file
// names carry the versions (libfoo.so.1.2.3).
std::set<std::string> mapped_shared_objects() {
  std::set<std::string> out;
  std::ifstream in("/proc/self/maps");
  for (std::string line; std::getline(in, line);) {
    // address perms offset dev inode path
    std::size_t pos = 0;
    for (int field = 0; field < 5 && pos != std::string::npos; ++field) {
      pos = line.find_first_not_of(' ', pos);
      pos = pos == std::string::npos ? pos : line.find(' ', pos);
    }
    if (pos == std::string::npos || (pos = line.find_first_not_of(' ', pos)) == std::string::npos) continue;
    std::string path = line.substr(pos);
    if (path.empty() || path[0] != '/') continue;
    const std::string deleted = " (deleted)";
    if (path.size() > deleted.size() && path.compare(path.size() - deleted.size(), deleted.size(), deleted) == 0)
      path.resize(path.size() - deleted.size());
    const std::string name = fs::path(path).filename().string();
    auto so = name.find(".so");
    if (so != std::string::npos && (so + 3 == name.size() || name[so + 3] == '.')) out.insert(path);
  }
  return out;
}

std::string canonical_or_same(const fs::path& p) {
  std::error_code ec;
  auto c = fs::weakly_canonical(p, ec);
  return ec ? p.string() : c.string();
}

}  // namespace

// --- run.json -----------------------------------------------------------------------------------

RunRecord::RunRecord(const fs::path& run_dir, const ExperimentSpec& spec, int threads, PluginRegistry& registry,
                     bool resume)
    : path_(run_dir / "run.json"), registry_(&registry) {
  json earlier = json::array();
  if (resume && entry_exists(path_)) {  // read_file refuses a FIFO, a device, a loop: replaced below
    try {
      json old = json::parse(read_file(path_));
      if (old.is_object()) {
        if (old.contains("earlier") && old["earlier"].is_array()) earlier = old["earlier"];
        old.erase("earlier");
        earlier.push_back(old);
      }
    } catch (const std::exception&) {
      // an unreadable record of an earlier invocation is replaced, not fatal
    }
  }
  json thread_info = {{"spec", spec.threads}, {"used", threads}, {"hardware", hardware_threads()}};
  if (const char* omp = std::getenv("OMP_NUM_THREADS")) thread_info["OMP_NUM_THREADS"] = omp;
  // The BLAS kernels the numbers were computed with (the runner sets Haswell when it is unset).
  const char* coretype = std::getenv("OPENBLAS_CORETYPE");
  json blas = {{"OPENBLAS_CORETYPE", coretype ? json(coretype) : json(nullptr)}};
  char cwd[4096] = {};
  j_ = {{"framework", {{"version", IL_VERSION}, {"git_commit", IL_GIT_COMMIT}, {"plugin_abi", IL_PLUGIN_ABI_VERSION}}},
        {"experiment", spec.experiment},
        {"command", command_line()},
        {"cwd", ::getcwd(cwd, sizeof cwd - 1) ? std::string(cwd) : std::string()},
        {"host", host_name()},
        {"cpu", {{"model", cpu_model()}, {"cores", ::sysconf(_SC_NPROCESSORS_ONLN)}}},
        {"threads", thread_info},
        {"blas", blas},
        {"logging", spec.logging},
        {"libraries", json::array()},
        {"plugins", json::array()},
        {"start_time", utc_now()},
        {"end_time", nullptr},
        {"outcome", "running"},
        {"exit_status", nullptr},
        {"resumed", resume}};
  if (!earlier.empty()) j_["earlier"] = earlier;
  refresh_loaded();
  write_file_atomic(path_, j_.dump(2) + "\n");
}

void RunRecord::refresh_loaded() {
  const std::set<std::string> mapped = mapped_shared_objects();
  // A plugin is a mapped file that is libil_<name>.so of the registry's search path; hashed once
  // (when first seen), so a file rebuilt during the run does not change the record.
  std::map<std::string, json> plugins;
  for (const auto& p : j_["plugins"]) plugins[p["file"].get<std::string>()] = p;
  for (const auto& name : registry_->available())
    for (const auto& dir : registry_->search_path()) {
      const std::string file = canonical_or_same(dir / ("libil_" + name + ".so"));
      if (!mapped.count(file) || plugins.count(file)) continue;
      json p = {{"name", name}, {"file", file}};
      try {
        p["sha256"] = sha256_file(file);
      } catch (const std::exception& e) {
        p["sha256"] = nullptr;
        p["error"] = e.what();
      }
      plugins[file] = p;
    }
  json libs = json::array(), list = json::array();
  for (const auto& path : mapped)
    if (!plugins.count(path)) libs.push_back({{"name", fs::path(path).filename().string()}, {"path", path}});
  for (auto& [file, p] : plugins) list.push_back(p);
  j_["libraries"] = libs;
  j_["plugins"] = list;
}

void RunRecord::finish(const std::string& outcome, const std::string& error) {
  refresh_loaded();
  j_["end_time"] = utc_now();
  j_["outcome"] = outcome;
  j_["exit_status"] = outcome == "completed" ? 0 : 1;  // what `runner` returns
  if (!error.empty()) j_["error"] = error;
  write_file_atomic(path_, j_.dump(2) + "\n");
}

}  // namespace il::detail
