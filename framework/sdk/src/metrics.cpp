#include "il/metrics.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>

#include "il/error.h"
#include "il/files.h"
#include "log_sinks.h"

namespace il {

void MetricsWriter::add_sink(std::unique_ptr<detail::LogSink> sink) {
  std::lock_guard<std::mutex> lock(mu_);
  sinks_.push_back(std::move(sink));
}

MetricsWriter::MetricsWriter(const std::filesystem::path& path)
    : path_(path), start_(std::chrono::steady_clock::now()) {
  fd_ = detail::open_append(path);
  if (fd_ < 0) throw Error(path.string() + ": cannot open for appending: " + std::strerror(errno));
}

MetricsWriter::~MetricsWriter() {
  if (fd_ >= 0) ::close(fd_);
}

double MetricsWriter::elapsed() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
}

void MetricsWriter::write(const std::string& stage, int64_t step, const MetricList& metrics) {
  nlohmann::json j = nlohmann::json::object();
  j["stage"] = stage;
  j["step"] = step;
  const double time = std::round(elapsed() * 1000.0) / 1000.0;
  const double wall_time = std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
  j["time"] = time;
  for (const auto& [k, v] : metrics) j[k] = std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
  std::string line = j.dump() + "\n";
  std::lock_guard<std::mutex> lock(mu_);
  const long before = size_locked();
  const char* p = line.data();
  std::size_t left = line.size();
  while (left > 0) {
    ssize_t w = ::write(fd_, p, left);
    if (w < 0) {
      if (errno == EINTR) continue;
      const int err = errno;
      // A full disk can take part of the line: cut it off again, so the file stays readable.
      // (should that fail too, the reader skips a truncated last line)
      [[maybe_unused]] const int cut = ::ftruncate(fd_, before);
      throw Error(path_.string() + ": write failed: " + std::strerror(err));
    }
    p += w;
    left -= static_cast<std::size_t>(w);
  }
  if (sinks_.empty()) return;
  // The other sinks see the record as the JSONL object holds it: a repeated key keeps its last value.
  MetricList unique;
  for (const auto& kv : metrics) {  // not a structured binding: clang 14 cannot capture one
    const std::string& k = kv.first;
    const double v = kv.second;
    auto it = std::find_if(unique.begin(), unique.end(), [&](const auto& e) { return e.first == k; });
    if (it != unique.end())
      it->second = v;
    else
      unique.emplace_back(k, v);
  }
  const detail::LogRecord rec{stage, step, time, wall_time, unique};
  for (auto& s : sinks_) s->write(rec);
}

long MetricsWriter::size_locked() const {
  struct stat st {};
  if (::fstat(fd_, &st) != 0) throw Error(path_.string() + ": cannot stat: " + std::strerror(errno));
  return st.st_size;
}

nlohmann::json MetricsWriter::mark() {
  std::lock_guard<std::mutex> lock(mu_);
  nlohmann::json m = {{"metrics.jsonl", static_cast<int64_t>(size_locked())}};
  nlohmann::json sinks = nlohmann::json::array();
  for (const auto& s : sinks_) sinks.push_back(s->mark());
  m["sinks"] = sinks;
  return m;
}

void MetricsWriter::rewind(const nlohmann::json& mark) {
  std::lock_guard<std::mutex> lock(mu_);
  const auto bad = [&](const std::string& what) {
    return Error(path_.string() + ": cannot go back to the journal's mark " + mark.dump() + ": " + what);
  };
  if (!mark.is_object() || !mark.contains("metrics.jsonl") || !mark["metrics.jsonl"].is_number_integer())
    throw bad("expected {\"metrics.jsonl\": bytes, \"sinks\": [...]}");
  const int64_t bytes = mark["metrics.jsonl"].get<int64_t>();
  if (bytes < 0 || bytes > size_locked()) throw bad("the file is shorter than the mark; was it edited?");
  if (::ftruncate(fd_, bytes) != 0) throw bad(std::strerror(errno));
  if (sinks_.empty()) return;
  const std::vector<MetricRecord> records = read_metrics(path_);
  const nlohmann::json& sinks = mark.contains("sinks") && mark["sinks"].is_array() ? mark["sinks"] : nlohmann::json();
  for (std::size_t i = 0; i < sinks_.size(); ++i)
    sinks_[i]->rewind(i < sinks.size() ? sinks[i] : nlohmann::json(), records);
}

std::vector<MetricRecord> read_metrics(const std::filesystem::path& path) {
  check_input_file(path, kMaxMetricsBytes);  // an ifstream would block on a FIFO, never end on a device
  std::ifstream in(path);
  if (!in) throw Error(path.string() + ": cannot read metrics: " + std::strerror(errno));
  std::vector<MetricRecord> out;
  std::string line;
  int lineno = 0;
  while (std::getline(in, line)) {
    ++lineno;
    if (line.empty()) continue;
    nlohmann::json j;
    try {
      j = nlohmann::json::parse(line);
    } catch (const std::exception& e) {
      if (in.peek() == EOF) break;  // a record cut short by a crash
      throw Error(path.string() + ":" + std::to_string(lineno) + ": malformed metrics record: " + e.what());
    }
    if (!j.is_object() || !j.contains("stage") || !j["stage"].is_string() || !j.contains("step") ||
        !j["step"].is_number_integer() || (j.contains("time") && !j["time"].is_number()))
      throw Error(path.string() + ":" + std::to_string(lineno) +
                  ": expected a record {\"stage\": string, \"step\": integer, \"time\": number, ...}");
    MetricRecord r;
    r.stage = j["stage"].get<std::string>();
    r.step = j["step"].get<int64_t>();
    r.time = j.value("time", 0.0);
    for (auto it = j.begin(); it != j.end(); ++it) {
      if (it.key() == "stage" || it.key() == "step" || it.key() == "time") continue;
      if (it->is_number())
        r.values.emplace_back(it.key(), it->get<double>());
      else if (it->is_null())
        r.values.emplace_back(it.key(), std::nan(""));
    }
    out.push_back(std::move(r));
  }
  return out;
}

}  // namespace il
