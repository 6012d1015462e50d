// Metrics as JSON Lines: one object per record {"stage", "step", "time", key: value...}, with
// SB3's key names (train/approx_kl, rollout/ep_rew_mean, eval/mean_reward). Each record is one
// write(2) on an O_APPEND descriptor, so a crash leaves at most a truncated last line, which
// read_metrics() skips; a failed write (a full disk) is cut off again before the error is thrown.
#pragma once
#include <chrono>
#include <filesystem>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace il {

using MetricList = std::vector<std::pair<std::string, double>>;

namespace detail {
class LogSink;  // CSV, TensorBoard (framework/sdk/src/log_sinks.h)
}

class MetricsWriter {
 public:
  explicit MetricsWriter(const std::filesystem::path& path);
  ~MetricsWriter();
  MetricsWriter(const MetricsWriter&) = delete;
  MetricsWriter& operator=(const MetricsWriter&) = delete;
  void write(const std::string& stage, int64_t step, const MetricList& metrics);
  double elapsed() const;  // seconds since the writer opened
  // A further sink that receives every record after its JSON line (the spec's `logging:`).
  void add_sink(std::unique_ptr<detail::LogSink> sink);
  // The journal: how far every log file has got (sizes), and going back to such a point. A
  // resumed stage rewinds to the mark of its start or of its last checkpoint, so the records a
  // killed attempt wrote after it are not doubled; progress.csv files are rebuilt from the rewound
  // metrics.jsonl, the one source of truth.
  nlohmann::json mark();
  void rewind(const nlohmann::json& mark);

 private:
  long size_locked() const;  // of metrics.jsonl; mu_ held
  std::vector<std::unique_ptr<detail::LogSink>> sinks_;
  int fd_ = -1;
  std::filesystem::path path_;
  std::chrono::steady_clock::time_point start_;
  std::mutex mu_;
};

struct MetricRecord {
  std::string stage;
  int64_t step = 0;
  double time = 0;
  MetricList values;
};
// Reads a metrics.jsonl; a malformed line other than a truncated last one is an error naming the
// file and line.
std::vector<MetricRecord> read_metrics(const std::filesystem::path& path);

}  // namespace il
