// Datasets of trajectories in HDF5. Two layouts; the loader reads both.
//
// Minari's (the default; Farama's standard for offline and imitation data, checked against
// minari/dataset/_storages/hdf5_storage.py, minari_storage.py and serialization.py). A dataset
// is a folder, the `<dataset_id>` folder of a Minari datasets root ($MINARI_DATASETS_PATH):
//
//   <folder>/data/metadata.json   dataset_id ("namespace/name-vN"), total_episodes, total_steps,
//                                 data_format "hdf5", jpeg_encoding false (pixels are stored raw),
//                                 observation_space / action_space (Minari's space JSON, as strings),
//                                 minari_version, algorithm_name, description, dataset_size (MB);
//                                 ours besides: il_env (the env component as YAML), il_source (who
//                                 produced the labels)
//   <folder>/data/main_data.hdf5  only the episode groups at its root:
//     /episode_<i>/               i = 0, 1, ...; attrs id, seed, total_steps T (int64),
//                                 rewards_sum/_mean/_std/_max/_min (float64)
//       observations/<part>       [T+1, ...] the T states acted in, then the final state (the
//                                 observation space is a Dict of the stored parts); uint8 parts
//                                 (pixels) chunked per 16 frames and gzip-compressed
//       actions                   float32 [T, action shape] (Discrete: int64 [T]): the actions
//                                 executed, as Minari users expect
//       rewards                   float64 [T]
//       terminations, truncations bool [T] (h5py's enum)
//       infos/                    a group (empty, as Minari's DataCollector writes it without infos)
//       infos/expert_actions      only where the labels differ from what was executed (DAgger: the
//                                 learner drives, the expert labels): float32 [T+1, action shape],
//                                 row t the expert's action at observations[t]; the final row is NaN
//                                 (-1 for Discrete: no label at the final state). Minari returns
//                                 it in EpisodeData.infos["expert_actions"].
//
// The single-file layout of earlier versions (`minari: false` in collect/dagger; old runs):
//
//   /                        attrs: format = "il-dataset-1", spaces (our space JSON), env, source,
//                            seeds (int64[]), total_steps, num_episodes, observation_parts
//   /episode_000000/         attrs: seed, length T, return, terminated, truncated
//       observations/<part>  [T+1, ...]
//       actions              float32 [T, action_dim]: the label (the expert's action)
//       actions_taken        float32 [T, action_dim] (optional): what was executed, when it
//                            differs from the label (DAgger's mixture policy)
//       rewards              float64 [T]; terminations, truncations uint8 [T]
//
// Training reads the labels: the expert's action (old `actions`, Minari `infos/expert_actions`),
// or the executed action where there are no separate labels. Writes go to a temporary name that
// is renamed when complete; loading validates every key's presence, dtype and shape (and that the
// file stores the bytes a shape declares) before allocating, so a truncated or foreign file is an
// error naming the file and the key.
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

enum class DatasetLayout { Minari, SingleFile };

struct DatasetMeta {
  std::string env;     // YAML of the env component
  std::string source;  // YAML/text describing who produced the labels
  std::vector<int64_t> seeds;
  DatasetLayout layout = DatasetLayout::Minari;
  std::string dataset_id = "il/dataset-v0";  // Minari: "namespace/name-vN" (check_dataset_id)
  std::string algorithm;                     // Minari: algorithm_name (e.g. "collect")
};

// Throws il::Error unless `id` is a Minari dataset id with a version: (namespace/)name-vN, the
// namespace and name made of letters, digits, '_' and '-' (namespaces may nest with '/').
void check_dataset_id(const std::string& id);

// `id` if given, else "<env_plugin>/<stage>-v0" (characters Minari does not allow become '_').
std::string default_dataset_id(const std::string& id, const std::string& env_plugin, const std::string& stage);

class DatasetWriter {
 public:
  // path: the dataset folder (Minari layout) or file (single-file layout); parts: the observation
  // parts to store (empty: all); store_taken: labels and executed actions differ (DAgger).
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
  // Writes the dataset-level metadata, closes and renames into place. Without commit() the
  // temporary file or folder is deleted.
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
  // Loads the whole dataset (episode metadata and all transitions of the requested parts).
  // `path`: a Minari dataset folder (holding data/), its data/ folder, or a single-file dataset.
  // The file is read in a child process that hands the data back (dataset_guard.cpp): libhdf5 can
  // crash or loop on a crafted file, and then that is an error naming the file, not a dead runner.
  static Dataset load(const std::filesystem::path& path, const std::vector<std::string>& parts = {});
  // The same without the child process: for the fuzz target, which wants libhdf5's crashes.
  static Dataset load_in_process(const std::filesystem::path& path, const std::vector<std::string>& parts = {});
  // Old single-file datasets: the env's full space; Minari layout: the stored parts.
  const ObservationSpace& observation_space() const { return obs_; }
  const ActionSpace& action_space() const { return act_; }
  const DatasetMeta& meta() const { return meta_; }
  const std::vector<DatasetEpisode>& episodes() const { return episodes_; }
  // The T acted-in states of every episode with their labels (final observations dropped).
  // The labels are the expert's actions where the dataset holds them apart from the executed ones.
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

// Converts a dataset (either layout; `src` as for Dataset::load, or a stage folder of a run that
// holds one) into a Minari dataset: <out_root>/<dataset_id>/data/{main_data.hdf5, metadata.json},
// so that MINARI_DATASETS_PATH=<out_root> minari.load_dataset(dataset_id) reads it. Refuses to
// overwrite an existing dataset. Returns the dataset folder.
std::filesystem::path export_minari_dataset(const std::filesystem::path& src, const std::string& dataset_id,
                                            const std::filesystem::path& out_root);

}  // namespace il
