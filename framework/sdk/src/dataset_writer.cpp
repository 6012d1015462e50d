// DatasetWriter: episodes into Minari's layout (a folder: data/main_data.hdf5 + data/metadata.json)
// or the single-file layout of earlier versions; il/dataset.h documents both.
#include <fcntl.h>
#include <unistd.h>

#include <cctype>
#include <cmath>
#include <cstring>
#include <limits>
#include <nlohmann/json.hpp>
#include <regex>

#include "hdf5_util.h"
#include "il/checkpoint.h"
#include "il/dataset.h"
#include "il/error.h"
#include "il/files.h"
#include "minari_spaces.h"

namespace il {

using h5::H5;

namespace {

const char* kOldFormat = "il-dataset-1";
// The Minari release whose reader this layout was checked against (minari/__init__.py on main,
// commit 1880118a, still reports 0.5.3; jpeg_encoding=false is understood after 0.5.3).
const char* kMinariVersion = "0.5.3";

hid_t native(DType t) { return t == DType::UInt8 ? H5T_NATIVE_UINT8 : H5T_NATIVE_FLOAT; }
hid_t file_type(DType t) { return t == DType::UInt8 ? H5T_STD_U8LE : H5T_IEEE_F32LE; }

std::vector<hsize_t> rows_of(hsize_t rows, const std::vector<int64_t>& shape) {
  std::vector<hsize_t> d = {rows};
  for (auto s : shape) d.push_back(static_cast<hsize_t>(s));
  return d;
}

void fsync_file(const std::filesystem::path& p) {
  const int fd = ::open(p.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throw Error(p.string() + ": cannot open to sync: " + std::strerror(errno));
  const int rc = ::fsync(fd);
  ::close(fd);
  if (rc != 0) throw Error(p.string() + ": cannot sync: " + std::strerror(errno));
}

}  // namespace

void check_dataset_id(const std::string& id) {
  // minari/dataset/minari_dataset.py DATASET_ID_RE, with the version required (MinariDatasetSpec
  // parses it) and ASCII word characters.
  static const std::regex re(R"(^(?:[-_A-Za-z0-9][-_A-Za-z0-9/]*[-_A-Za-z0-9]+/)?[-_A-Za-z0-9]+?-v[0-9]+$)");
  if (id.size() > 200 || !std::regex_match(id, re) || id.find("//") != std::string::npos)
    throw Error("dataset id '" + printable(id) +
                "' is not a Minari dataset id: expected (namespace/)name-vN, e.g. my_env/expert-v0 (letters, "
                "digits, '_' and '-')");
}

std::string default_dataset_id(const std::string& id, const std::string& env_plugin, const std::string& stage) {
  if (!id.empty()) return id;
  auto clean = [](std::string s) {
    for (char& c : s)
      if (!std::isalnum(static_cast<unsigned char>(c)) && c != '-' && c != '_') c = '_';
    return s.empty() ? std::string("il") : s;
  };
  return clean(env_plugin) + "/" + clean(stage) + "-v0";
}

struct DatasetWriter::Impl {
  std::filesystem::path path;
  AtomicFile out;
  std::filesystem::path h5_path;
  H5 file;
  ObservationSpace space, stored;  // stored: the parts written, in order
  ActionSpace actions;
  DatasetMeta meta;
  std::vector<std::string> parts;
  bool store_taken = false;
  bool minari() const { return meta.layout == DatasetLayout::Minari; }
  struct Pending {  // an episode being recorded
    bool open = false;
    int64_t seed = 0;
    std::vector<std::vector<uint8_t>> obs;
    std::vector<float> labels, taken;
    std::vector<double> rewards;
    std::vector<uint8_t> term, trunc;
  };
  std::vector<Pending> pending;
  Pending& get(int h) {
    if (h < 0 || h >= static_cast<int>(pending.size()) || !pending[h].open)
      throw Error("dataset: no open episode " + std::to_string(h));
    return pending[h];
  }
  int64_t episodes = 0, total = 0;
  std::vector<int64_t> seeds;
  explicit Impl(const std::filesystem::path& p) : path(p), out(p) {}

  void write_old(Pending& m, const char* name, hsize_t T);
  void write_minari(Pending& m, const std::string& name, hsize_t T);
  void commit_minari();
};

DatasetWriter::DatasetWriter(const std::filesystem::path& path, const ObservationSpace& space,
                             const ActionSpace& actions, const DatasetMeta& meta, std::vector<std::string> parts,
                             bool store_taken)
    : impl_(std::make_unique<Impl>(path)) {
  h5::quiet();
  auto& m = *impl_;
  m.space = space;
  m.actions = actions;
  m.meta = meta;
  m.parts = parts.empty() ? space.names() : std::move(parts);
  for (const auto& p : m.parts) m.stored.parts.push_back(space.at(p));
  m.store_taken = store_taken;
  hid_t fcpl = H5P_DEFAULT;
  H5 plist;
  if (m.minari()) {
    check_dataset_id(meta.dataset_id);
    std::filesystem::create_directories(m.out.temp_path() / "data");
    m.h5_path = m.out.temp_path() / "data" / "main_data.hdf5";
    // h5py's track_order=True, as Minari opens the file: episodes list in the order written.
    plist = H5(H5Pcreate(H5P_FILE_CREATE), H5Pclose);
    H5Pset_link_creation_order(plist, H5P_CRT_ORDER_TRACKED | H5P_CRT_ORDER_INDEXED);
    fcpl = plist;
  } else {
    m.h5_path = m.out.temp_path();
  }
  m.file = H5(h5::check(H5Fcreate(m.h5_path.c_str(), H5F_ACC_TRUNC, fcpl, H5P_DEFAULT),
                        path.string() + ": cannot create HDF5 file"),
              H5Fclose);
}

DatasetWriter::~DatasetWriter() = default;

int64_t DatasetWriter::episodes_written() const { return impl_->episodes; }
int64_t DatasetWriter::steps_written() const { return impl_->total; }

int DatasetWriter::begin_episode(int64_t seed) {
  auto& w = *impl_;
  int h = 0;
  while (h < static_cast<int>(w.pending.size()) && w.pending[h].open) ++h;
  if (h == static_cast<int>(w.pending.size())) w.pending.emplace_back();
  auto& m = w.pending[h];
  m.open = true;
  m.seed = seed;
  // A slot's buffers keep their capacity from its earlier episodes: growing a pixel episode's
  // buffer from empty re-copied it about ten times and touched fresh pages each time (collecting
  // the tutorial's demos: ~1 s of memmove and page faults on the thread the other one waits for).
  m.obs.resize(w.parts.size());
  for (auto& o : m.obs) o.clear();
  m.labels.clear(), m.taken.clear(), m.rewards.clear(), m.term.clear(), m.trunc.clear();
  return h;
}

void DatasetWriter::add_step(int episode, const Observation& obs, std::span<const float> label, double reward,
                             bool terminated, bool truncated, std::span<const float> taken) {
  auto& w = *impl_;
  auto& m = w.get(episode);
  if (static_cast<int64_t>(label.size()) != w.actions.dim()) throw Error("dataset: label of the wrong size");
  if (!taken.empty() && static_cast<int64_t>(taken.size()) != w.actions.dim())
    throw Error("dataset: executed action of the wrong size");
  for (std::size_t i = 0; i < w.parts.size(); ++i) {
    int k = obs.index(w.parts[i]);
    if (k < 0) throw Error("dataset: the observation lacks part '" + w.parts[i] + "'");
    const uint8_t* p = obs.bytes(k);
    m.obs[i].insert(m.obs[i].end(), p, p + w.stored.parts[i].box.bytes());
  }
  m.labels.insert(m.labels.end(), label.begin(), label.end());
  if (w.store_taken) {
    if (taken.empty()) taken = label;
    m.taken.insert(m.taken.end(), taken.begin(), taken.end());
  }
  m.rewards.push_back(reward);
  m.term.push_back(terminated);
  m.trunc.push_back(truncated);
}

void DatasetWriter::end_episode(int episode, const Observation& final_obs) {
  auto& w = *impl_;
  auto& m = w.get(episode);
  for (std::size_t i = 0; i < w.parts.size(); ++i) {
    int k = final_obs.index(w.parts[i]);
    if (k < 0) throw Error("dataset: the final observation lacks part '" + w.parts[i] + "'");
    const uint8_t* p = final_obs.bytes(k);
    m.obs[i].insert(m.obs[i].end(), p, p + w.stored.parts[i].box.bytes());
  }
  const auto T = static_cast<hsize_t>(m.rewards.size());
  if (w.minari()) {
    w.write_minari(m, "episode_" + std::to_string(w.episodes), T);
  } else {
    char name[32];
    std::snprintf(name, sizeof name, "episode_%06lld", static_cast<long long>(w.episodes));
    w.write_old(m, name, T);
  }
  w.seeds.push_back(m.seed);
  w.total += static_cast<int64_t>(T);
  ++w.episodes;
  m.open = false;  // the buffers stay for the slot's next episode (begin_episode)
}

void DatasetWriter::Impl::write_old(Pending& m, const char* name, hsize_t T) {
  const std::string where = path.string() + ": " + name;
  H5 g = h5::create_group(file, name, where);
  H5 og = h5::create_group(g, "observations", where);
  for (std::size_t i = 0; i < parts.size(); ++i) {
    const Box& b = stored.parts[i].box;
    h5::write_dataset(og, parts[i].c_str(), native(b.dtype), file_type(b.dtype), rows_of(T + 1, b.shape),
                      m.obs[i].data(), b.dtype == DType::UInt8);
  }
  const auto dim = static_cast<hsize_t>(actions.dim());
  h5::write_dataset(g, "actions", H5T_NATIVE_FLOAT, H5T_IEEE_F32LE, {T, dim}, m.labels.data(), false);
  if (store_taken)
    h5::write_dataset(g, "actions_taken", H5T_NATIVE_FLOAT, H5T_IEEE_F32LE, {T, dim}, m.taken.data(), false);
  h5::write_dataset(g, "rewards", H5T_NATIVE_DOUBLE, H5T_IEEE_F64LE, {T}, m.rewards.data(), false);
  h5::write_dataset(g, "terminations", H5T_NATIVE_UINT8, H5T_STD_U8LE, {T}, m.term.data(), false);
  h5::write_dataset(g, "truncations", H5T_NATIVE_UINT8, H5T_STD_U8LE, {T}, m.trunc.data(), false);
  double ret = 0;
  for (double r : m.rewards) ret += r;
  h5::write_int_attr(g, "seed", m.seed);
  h5::write_int_attr(g, "length", static_cast<int64_t>(T));
  h5::write_double_attr(g, "return", ret);
  h5::write_uint8_attr(g, "terminated", T ? m.term.back() : 0);
  h5::write_uint8_attr(g, "truncated", T ? m.trunc.back() : 0);
}

void DatasetWriter::Impl::write_minari(Pending& m, const std::string& name, hsize_t T) {
  const std::string where = path.string() + ": " + name;
  H5 g = h5::create_group(file, name.c_str(), where);
  // Observations: a Dict space, one sub-dataset per stored part.
  H5 og = h5::create_group(g, "observations", where);
  for (std::size_t i = 0; i < parts.size(); ++i) {
    const Box& b = stored.parts[i].box;
    h5::write_dataset(og, parts[i].c_str(), native(b.dtype), file_type(b.dtype), rows_of(T + 1, b.shape),
                      m.obs[i].data(), b.dtype == DType::UInt8);
  }
  // Actions: what was executed (the label itself unless the writer keeps them apart).
  const std::vector<float>& executed = store_taken ? m.taken : m.labels;
  const auto n = static_cast<std::size_t>(T) * static_cast<std::size_t>(actions.dim());
  if (actions.discrete) {
    std::vector<int64_t> a(n);
    for (std::size_t i = 0; i < n; ++i) a[i] = static_cast<int64_t>(std::lround(executed[i]));
    h5::write_dataset(g, "actions", H5T_NATIVE_INT64, H5T_STD_I64LE, {T}, a.data(), false);
  } else {
    h5::write_dataset(g, "actions", H5T_NATIVE_FLOAT, H5T_IEEE_F32LE, rows_of(T, actions.box.shape), executed.data(),
                      false);
  }
  h5::write_dataset(g, "rewards", H5T_NATIVE_DOUBLE, H5T_IEEE_F64LE, {T}, m.rewards.data(), false);
  H5 file_bool = h5::bool_type(H5T_STD_I8LE), mem_bool = h5::bool_type(H5T_NATIVE_UINT8);
  h5::write_dataset(g, "terminations", mem_bool, file_bool, {T}, m.term.data(), false);
  h5::write_dataset(g, "truncations", mem_bool, file_bool, {T}, m.trunc.data(), false);
  H5 ig = h5::create_group(g, "infos", where);
  if (store_taken) {
    // The expert's labels, aligned with observations as Minari's infos are: no label at the end.
    const auto dim = static_cast<std::size_t>(actions.dim());
    if (actions.discrete) {
      std::vector<int64_t> e(n + dim, -1);
      for (std::size_t i = 0; i < n; ++i) e[i] = static_cast<int64_t>(std::lround(m.labels[i]));
      h5::write_dataset(ig, "expert_actions", H5T_NATIVE_INT64, H5T_STD_I64LE, {T + 1}, e.data(), false);
    } else {
      std::vector<float> e(m.labels.begin(), m.labels.end());
      e.resize(n + dim, std::numeric_limits<float>::quiet_NaN());
      h5::write_dataset(ig, "expert_actions", H5T_NATIVE_FLOAT, H5T_IEEE_F32LE, rows_of(T + 1, actions.box.shape),
                        e.data(), false);
    }
  }
  // Episode attributes: Minari's (id, seed, total_steps) and its DataCollector's reward statistics.
  h5::write_int_attr(g, "id", episodes);
  h5::write_int_attr(g, "seed", m.seed);
  h5::write_int_attr(g, "total_steps", static_cast<int64_t>(T));
  double sum = 0, mx = -INFINITY, mn = INFINITY;
  for (double r : m.rewards) sum += r, mx = std::max(mx, r), mn = std::min(mn, r);
  const double mean = T ? sum / static_cast<double>(T) : NAN;
  double var = 0;
  for (double r : m.rewards) var += (r - mean) * (r - mean);
  h5::write_double_attr(g, "rewards_sum", sum);
  h5::write_double_attr(g, "rewards_mean", mean);
  h5::write_double_attr(g, "rewards_std", T ? std::sqrt(var / static_cast<double>(T)) : NAN);  // numpy's std
  h5::write_double_attr(g, "rewards_max", T ? mx : NAN);
  h5::write_double_attr(g, "rewards_min", T ? mn : NAN);
}

void DatasetWriter::Impl::commit_minari() {
  using ojson = nlohmann::ordered_json;
  fsync_file(h5_path);
  const double mb = static_cast<double>(std::filesystem::file_size(h5_path)) / 1e6;
  ojson md;
  md["total_episodes"] = episodes;
  md["total_steps"] = total;
  md["data_format"] = "hdf5";
  md["jpeg_encoding"] = false;  // pixels are stored as they are (lossless)
  md["observation_space"] = minari::observation_space_json(stored);
  md["action_space"] = minari::action_space_json(actions);
  md["dataset_id"] = meta.dataset_id;
  md["algorithm_name"] = meta.algorithm.empty() ? "il" : meta.algorithm;
  md["description"] = "Recorded by the '" + md["algorithm_name"].get<std::string>() +
                      "' stage of the il framework; the env component and the labels' source are in il_env and "
                      "il_source" +
                      std::string(store_taken ? "; infos/expert_actions holds the expert's labels" : "");
  md["minari_version"] = kMinariVersion;
  md["dataset_size"] = std::round(mb * 10) / 10;  // MB with one decimal, as Minari's get_size()
  md["il_env"] = meta.env;
  md["il_source"] = meta.source;
  write_file_atomic(out.temp_path() / "data" / "metadata.json", md.dump() + "\n");
}

void DatasetWriter::commit() {
  auto& m = *impl_;
  for (const auto& p : m.pending)
    if (p.open) throw Error("dataset: commit with an episode still open");
  if (!m.minari()) {
    h5::write_string_attr(m.file, "format", kOldFormat);
    h5::write_string_attr(m.file, "spaces", spaces_to_json(m.space, m.actions));
    h5::write_string_attr(m.file, "env", m.meta.env);
    h5::write_string_attr(m.file, "source", m.meta.source);
    h5::write_int_array_attr(m.file, "seeds", m.seeds);
    h5::write_int_attr(m.file, "num_episodes", m.episodes);
    h5::write_int_attr(m.file, "total_steps", m.total);
    std::string parts;
    for (const auto& p : m.parts) parts += (parts.empty() ? "" : ",") + p;
    h5::write_string_attr(m.file, "observation_parts", parts);
  }
  if (H5Fflush(m.file, H5F_SCOPE_GLOBAL) < 0) throw Error(m.path.string() + ": cannot flush the HDF5 file");
  m.file.reset();
  if (m.minari()) m.commit_minari();
  m.out.commit();
}

}  // namespace il
