// The metrics writer's extra sinks besides metrics.jsonl: SB3's progress.csv per stage and
// TensorBoard event files. Internal to il_sdk: plugins only see StageContext::log_metrics, and
// il/metrics.h (plugin-facing, ABI-locked) keeps its layout, so the sinks are attached from here.
#pragma once
#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "il/metrics.h"

namespace il {

namespace detail {

namespace fs = std::filesystem;

// One record as every sink sees it; `time` is metrics.jsonl's (s since the writer opened, ms
// precision), `wall_time` the Unix time of the record.
struct LogRecord {
  const std::string& stage;
  int64_t step;
  double time;
  double wall_time;
  const MetricList& values;  // keys unique, as in the JSONL object
};

class LogSink {
 public:
  virtual ~LogSink() = default;
  virtual void write(const LogRecord& r) = 0;
  // MetricsWriter's journal (see there): the sink's files at this point (null: nothing to
  // remember), and the way back to such a point. `records` is metrics.jsonl after its rewind.
  virtual nlohmann::json mark() const { return nullptr; }
  virtual void rewind(const nlohmann::json& mark, const std::vector<MetricRecord>& records) = 0;
};

// Opens a run file for appending (creating it); a FIFO, device, directory or symlink in its place
// is an error naming it. -1 with errno for the other failures.
int open_append(const fs::path& path, int extra_flags = 0);

// The names `logging:` accepts, in their default order; "jsonl" is always on.
const std::vector<std::string>& log_sink_names();
// A sink writing into the run directory; null for "jsonl" (MetricsWriter itself).
std::unique_ptr<LogSink> make_log_sink(const std::string& name, const fs::path& run_dir);

// <run>/<stage>/progress.csv with SB3's semantics: one row per record, the header the union of
// the keys seen so far (the file is rewritten atomically when a key appears), empty cells for
// absent keys. Columns: step, time, then the metrics in order of first appearance; records of RL
// stages (SB3's time/fps or rollout/ keys) also get time/total_timesteps = step.
class CsvSink : public LogSink {
 public:
  explicit CsvSink(fs::path run_dir) : run_dir_(std::move(run_dir)) {}
  ~CsvSink() override;
  void write(const LogRecord& r) override;
  // Every progress.csv is rebuilt from the records (a derived view of metrics.jsonl).
  void rewind(const nlohmann::json& mark, const std::vector<MetricRecord>& records) override;

 private:
  struct File {
    fs::path path;
    int fd = -1;
    std::vector<std::string> columns;
  };
  File& open(const std::string& stage);
  void rewrite(File& f, std::size_t added);
  fs::path run_dir_;
  std::map<std::string, File> files_;
};

// <run>/tensorboard/events.out.tfevents.<unix time>.<host>: a file_version event, then one Event
// per record with a simple_value per metric, tagged "<stage>/<key>". Created at the first record.
class TensorBoardSink : public LogSink {
 public:
  explicit TensorBoardSink(fs::path run_dir) : dir_(std::move(run_dir) / "tensorboard") {}
  ~TensorBoardSink() override;
  void write(const LogRecord& r) override;
  // {file name: size} of the event files; rewinding truncates them and deletes later ones.
  nlohmann::json mark() const override;
  void rewind(const nlohmann::json& mark, const std::vector<MetricRecord>& records) override;
  const fs::path& path() const { return path_; }

 private:
  void open(double wall_time);
  fs::path dir_, path_;
  int fd_ = -1;
};

// `runner resume --only STAGE` runs one stage again between others: its earlier records leave
// metrics.jsonl, its progress.csv and the TensorBoard event files (the other stages' records stay),
// so its curves are not doubled. Each file is rewritten atomically; a malformed one is an error
// naming it (a truncated last record, as a kill leaves it, is dropped).
void drop_stage_records(const fs::path& run_dir, const std::string& stage);

// The encodings, exposed for the tests.
uint32_t crc32c(std::string_view data, uint32_t crc = 0);  // Castagnoli, reflected 0x82F63B78
uint32_t masked_crc32c(std::string_view data);             // TFRecord's mask of crc32c
// TFRecord framing: uint64 length, masked CRC of the length, data, masked CRC of the data.
std::string tfrecord(std::string_view data);
std::string tb_file_version_event(double wall_time);
std::string tb_scalars_event(double wall_time, int64_t step, const std::string& tag_prefix, const MetricList& values);

}  // namespace detail
}  // namespace il
