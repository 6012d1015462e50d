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

// --- SHA-256 (FIPS 180-4) -----------------------------------------------------------------------

namespace {

class Sha256 {
 public:
  void update(std::string_view data) {
    for (unsigned char c : data) {
      block_[fill_++] = c;
      if (fill_ == 64) compress(), fill_ = 0;
    }
    bytes_ += data.size();
  }
  std::string hex() {
    const uint64_t bits = bytes_ * 8;
    update(std::string_view("\x80", 1));
    while (fill_ != 56) update(std::string_view("\0", 1));
    for (int i = 7; i >= 0; --i) block_[fill_++] = static_cast<unsigned char>(bits >> (8 * i));
    compress();
    static const char* digits = "0123456789abcdef";
    std::string out;
    for (uint32_t w : h_)
      for (int i = 28; i >= 0; i -= 4) out += digits[(w >> i) & 0xf];
    return out;
  }

 private:
  static uint32_t rotr(uint32_t x, int n) { return (x >> n) | (x << (32 - n)); }
  void compress() {
    static constexpr std::array<uint32_t, 64> k = {
        0x428a2f98, 0x71374491, 0xb5c0fbcf, 0xe9b5dba5, 0x3956c25b, 0x59f111f1, 0x923f82a4, 0xab1c5ed5,
        0xd807aa98, 0x12835b01, 0x243185be, 0x550c7dc3, 0x72be5d74, 0x80deb1fe, 0x9bdc06a7, 0xc19bf174,
        0xe49b69c1, 0xefbe4786, 0x0fc19dc6, 0x240ca1cc, 0x2de92c6f, 0x4a7484aa, 0x5cb0a9dc, 0x76f988da,
        0x983e5152, 0xa831c66d, 0xb00327c8, 0xbf597fc7, 0xc6e00bf3, 0xd5a79147, 0x06ca6351, 0x14292967,
        0x27b70a85, 0x2e1b2138, 0x4d2c6dfc, 0x53380d13, 0x650a7354, 0x766a0abb, 0x81c2c92e, 0x92722c85,
        0xa2bfe8a1, 0xa81a664b, 0xc24b8b70, 0xc76c51a3, 0xd192e819, 0xd6990624, 0xf40e3585, 0x106aa070,
        0x19a4c116, 0x1e376c08, 0x2748774c, 0x34b0bcb5, 0x391c0cb3, 0x4ed8aa4a, 0x5b9cca4f, 0x682e6ff3,
        0x748f82ee, 0x78a5636f, 0x84c87814, 0x8cc70208, 0x90befffa, 0xa4506ceb, 0xbef9a3f7, 0xc67178f2};
    std::array<uint32_t, 64> w{};
    for (int i = 0; i < 16; ++i)
      w[i] = uint32_t(block_[4 * i]) << 24 | uint32_t(block_[4 * i + 1]) << 16 | uint32_t(block_[4 * i + 2]) << 8 |
             uint32_t(block_[4 * i + 3]);
    for (int i = 16; i < 64; ++i) {
      uint32_t s0 = rotr(w[i - 15], 7) ^ rotr(w[i - 15], 18) ^ (w[i - 15] >> 3);
      uint32_t s1 = rotr(w[i - 2], 17) ^ rotr(w[i - 2], 19) ^ (w[i - 2] >> 10);
      w[i] = w[i - 16] + s0 + w[i - 7] + s1;
    }
    uint32_t a = h_[0], b = h_[1], c = h_[2], d = h_[3], e = h_[4], f = h_[5], g = h_[6], h = h_[7];
    for (int i = 0; i < 64; ++i) {
      uint32_t t1 = h + (rotr(e, 6) ^ rotr(e, 11) ^ rotr(e, 25)) + ((e & f) ^ (~e & g)) + k[i] + w[i];
      uint32_t t2 = (rotr(a, 2) ^ rotr(a, 13) ^ rotr(a, 22)) + ((a & b) ^ (a & c) ^ (b & c));
      h = g, g = f, f = e, e = d + t1, d = c, c = b, b = a, a = t1 + t2;
    }
    h_[0] += a, h_[1] += b, h_[2] += c, h_[3] += d, h_[4] += e, h_[5] += f, h_[6] += g, h_[7] += h;
  }
  std::array<uint32_t, 8> h_ = {0x6a09e667, 0xbb67ae85, 0x3c6ef372, 0xa54ff53a,
                                0x510e527f, 0x9b05688c, 0x1f83d9ab, 0x5be0cd19};
  std::array<unsigned char, 64> block_{};
  std::size_t fill_ = 0;
  uint64_t bytes_ = 0;
};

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

std::string sha256_hex(std::string_view data) {
  Sha256 h;
  h.update(data);
  return h.hex();
}

std::string sha256_file(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw Error(file.string() + ": cannot read to hash it");
  Sha256 h;
  std::array<char, 1 << 16> buf;
  while (in) {
    in.read(buf.data(), buf.size());
    h.update(std::string_view(buf.data(), static_cast<std::size_t>(in.gcount())));
  }
  if (in.bad()) throw Error(file.string() + ": read error while hashing it");
  return h.hex();
}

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
  char cwd[4096] = {};
  j_ = {{"framework", {{"version", IL_VERSION}, {"git_commit", IL_GIT_COMMIT}, {"plugin_abi", IL_PLUGIN_ABI_VERSION}}},
        {"experiment", spec.experiment},
        {"command", command_line()},
        {"cwd", ::getcwd(cwd, sizeof cwd - 1) ? std::string(cwd) : std::string()},
        {"host", host_name()},
        {"cpu", {{"model", cpu_model()}, {"cores", ::sysconf(_SC_NPROCESSORS_ONLN)}}},
        {"threads", thread_info},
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

std::string utc_now() {
  std::time_t now = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&now, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

std::string host_name() {
  char host[256] = {};
  if (::gethostname(host, sizeof host - 1) != 0) return "unknown";
  return host;
}

}  // namespace il::detail
