// Readers for the metrics sinks' files, independent of the framework's writers: TensorBoard event
// files (TFRecord framing, CRC-32C computed bit by bit, the protobuf fields of Event), progress.csv,
// and a check that every sink of a run holds what its metrics.jsonl holds.
#pragma once
#include <cstdint>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

namespace il::test {

struct Event {
  double wall_time = 0;
  int64_t step = 0;
  std::string file_version;
  std::vector<std::pair<std::string, float>> values;  // tag, simple_value
};
// The events of one file; framing and CRC errors are test failures.
std::vector<Event> read_events(const std::filesystem::path& file);

// The cells of every line (numbers only: no quoting expected).
std::vector<std::vector<std::string>> read_csv(const std::filesystem::path& file);

// Every sink of a run holds the same records as its metrics.jsonl: the TensorBoard files (at
// most `max_event_files`, one per runner process) and each stage's progress.csv.
void expect_sinks_equal_jsonl(const std::filesystem::path& run, std::size_t max_event_files = 1);

}  // namespace il::test
