// Internal: an opened dataset of either layout (il/dataset.h), read one whole episode at a time.
// Dataset::load_in_process keeps the transitions; export_minari_dataset rewrites every episode.
#pragma once
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "il/dataset.h"

namespace il::detail {

struct StoredEpisode {
  int64_t seed = 0, length = 0;
  std::vector<std::vector<uint8_t>> obs;  // per DatasetSource::parts, (length + 1) observations
  std::vector<float> actions;             // executed, [length * action dim]
  std::vector<float> labels;              // the expert's, [length * action dim]; empty: = actions
  std::vector<double> rewards;
  std::vector<uint8_t> term, trunc;
};

class DatasetSource {
 public:
  // Resolves `path` (a Minari dataset folder, its data/ folder, main_data.hdf5 or a single file),
  // opens it and validates the dataset-level metadata. `want`: parts to read (empty: all stored).
  DatasetSource(const std::filesystem::path& path, const std::vector<std::string>& want);
  ~DatasetSource();
  DatasetSource(const DatasetSource&) = delete;
  DatasetSource& operator=(const DatasetSource&) = delete;

  DatasetLayout layout() const;
  const std::string& file() const;        // the HDF5 file, for messages
  const ObservationSpace& space() const;  // Dataset::observation_space()
  const ActionSpace& actions() const;
  const DatasetMeta& meta() const;
  const std::vector<std::string>& parts() const;  // the parts read, in order
  int64_t episodes() const;
  int64_t total_steps() const;
  // Episode e; episodes are read in order 0, 1, ... (their steps are checked against total_steps).
  StoredEpisode read(int64_t e);
  // The same into `ep`, whose buffers are reused: an episode of frames is tens of MB, and fresh
  // memory costs a page fault per page.
  void read(int64_t e, StoredEpisode& ep);
  // After the last episode: the episodes held exactly total_steps steps.
  void finish() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Every episode of `src` in order, read into one reused StoredEpisode and handed to `fn` with its
// summary (seed, length, return, how it ended); then src.finish().
void for_each_episode(DatasetSource& src, const std::function<void(const StoredEpisode&, const DatasetEpisode&)>& fn);

// Appends an episode's `length` rows to t through the one-row view: part i's row r is at
// parts[i] + r row_bytes[i], the labels' row r at labels + r dim floats (any alignment).
void append_rows(Transitions& t, Observation& view, const std::vector<std::string>& names,
                 const std::vector<const char*>& parts, const std::vector<std::size_t>& row_bytes, const char* labels,
                 int64_t dim, int64_t length);

}  // namespace il::detail
