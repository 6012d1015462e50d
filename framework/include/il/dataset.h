// Datasets of trajectories in HDF5, laid out like Minari (Farama's dataset format) so Python
// users can read them with h5py:
//
//   /                        attrs: format = "il-dataset-1", observation_space / action_space
//                            (JSON), env (the env component as YAML), source (who collected it,
//                            e.g. the expert component), seeds (int64[]), total_steps, num_episodes
//   /episode_000000/         attrs: seed, length T, return, terminated, truncated
//       observations/<part>  [T+1, ...] (the T states acted in, then the final state);
//                            uint8 parts (pixels) chunked per frame block and gzip-compressed
//       actions              float32 [T, action_dim]: the label (the expert's action)
//       actions_taken        float32 [T, action_dim] (optional): what was executed, when it
//                            differs from the label (DAgger's mixture policy)
//       rewards              float64 [T]
//       terminations         uint8 [T]
//       truncations          uint8 [T]
//
// Files are written to a temporary name and renamed when complete; loading validates the format
// tag, every dataset's presence, dtype and shape, so a truncated or foreign file is a clear error.
#pragma once
#include <cstdint>
#include <filesystem>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "il/observation.h"
#include "il/spaces.h"

namespace il {

// Transitions in memory for training: the stored parts as contiguous [N, ...] arrays and the
// action labels [N, dim]. DAgger appends to it round after round.
class Transitions {
 public:
  Transitions() = default;
  Transitions(ObservationSpace space, std::vector<std::string> parts, int64_t action_dim);
  int64_t size() const { return n_; }
  int64_t action_dim() const { return action_dim_; }
  const ObservationSpace& space() const { return space_; }  // only the stored parts
  const std::vector<std::string>& parts() const { return parts_; }
  const uint8_t* part(const std::string& name) const;
  std::size_t part_bytes(const std::string& name) const;  // bytes of one observation of the part
  const float* actions() const { return actions_.data(); }
  void reserve(int64_t n);
  // Appends one transition: obs holds (at least) the stored parts.
  void add(const Observation& obs, std::span<const float> label);
  void append(const Transitions& other);
  // A batch of the given rows, as a ObservationBatch of the stored parts (for Policy::act).
  void gather(const std::vector<int64_t>& rows, ObservationBatch& out, std::vector<float>* labels = nullptr) const;

 private:
  int index(const std::string& name) const;
  ObservationSpace space_;
  std::vector<std::string> parts_;
  std::vector<std::vector<uint8_t>> data_;
  std::vector<float> actions_;
  int64_t n_ = 0, action_dim_ = 0;
};

struct DatasetMeta {
  std::string env;     // YAML of the env component
  std::string source;  // YAML/text describing who produced the labels
  std::vector<int64_t> seeds;
};

class DatasetWriter {
 public:
  // parts: the observation parts to store (empty: all).
  DatasetWriter(const std::filesystem::path& path, const ObservationSpace& space, const ActionSpace& actions,
                const DatasetMeta& meta, std::vector<std::string> parts = {}, bool store_taken = false);
  ~DatasetWriter();
  DatasetWriter(const DatasetWriter&) = delete;
  DatasetWriter& operator=(const DatasetWriter&) = delete;

  // Several episodes may be recorded at once (one per env copy); each is written when it ends.
  int begin_episode(int64_t seed);  // returns the episode's handle
  void add_step(int episode, const Observation& obs, std::span<const float> label, double reward, bool terminated,
                bool truncated, std::span<const float> taken = {});
  void end_episode(int episode, const Observation& final_obs);
  int64_t episodes_written() const;
  int64_t steps_written() const;
  // Writes the file-level attributes, closes and renames into place. Without commit() the
  // temporary file is deleted.
  void commit();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

struct DatasetEpisode {
  int64_t seed = 0, length = 0;
  double ret = 0;
  bool terminated = false, truncated = false;
};

class Dataset {
 public:
  // Loads the whole file (episode metadata and all transitions of the requested parts). The file
  // is read in a child process first (dataset_guard.cpp): libhdf5 can crash or loop on a crafted
  // file, and then that is an error naming the file instead of a dead runner.
  static Dataset load(const std::filesystem::path& path, const std::vector<std::string>& parts = {});
  // The same without the child process: for the fuzz target, which wants libhdf5's crashes.
  static Dataset load_in_process(const std::filesystem::path& path, const std::vector<std::string>& parts = {});
  const ObservationSpace& observation_space() const { return obs_; }  // the file's full space
  const ActionSpace& action_space() const { return act_; }
  const DatasetMeta& meta() const { return meta_; }
  const std::vector<DatasetEpisode>& episodes() const { return episodes_; }
  // The T acted-in states of every episode with their labels (final observations dropped).
  const Transitions& transitions() const { return transitions_; }
  // Row ranges [begin, end) of each episode inside transitions().
  const std::vector<std::pair<int64_t, int64_t>>& episode_rows() const { return rows_; }

 private:
  ObservationSpace obs_;
  ActionSpace act_;
  DatasetMeta meta_;
  std::vector<DatasetEpisode> episodes_;
  Transitions transitions_;
  std::vector<std::pair<int64_t, int64_t>> rows_;
};

}  // namespace il
