#include "il/dataset.h"

#include <hdf5.h>

#include <cstring>
#include <nlohmann/json.hpp>

#include "il/checkpoint.h"
#include "il/error.h"
#include "il/files.h"

namespace il {

namespace {

const char* kFormat = "il-dataset-1";

// Owns an HDF5 identifier and closes it with the matching function.
struct H5 {
  hid_t id = -1;
  herr_t (*close)(hid_t) = nullptr;
  H5() = default;
  H5(hid_t i, herr_t (*c)(hid_t)) : id(i), close(c) {}
  H5(const H5&) = delete;
  H5& operator=(const H5&) = delete;
  H5(H5&& o) noexcept : id(o.id), close(o.close) { o.id = -1; }
  H5& operator=(H5&& o) noexcept {
    reset();
    id = o.id, close = o.close, o.id = -1;
    return *this;
  }
  ~H5() { reset(); }
  void reset() {
    if (id >= 0 && close) close(id);
    id = -1;
  }
  operator hid_t() const { return id; }
};

// HDF5 prints its own error stack to stderr by default; we report our own messages instead.
void quiet_hdf5() {
  static bool done = [] {
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    return true;
  }();
  (void)done;
}

hid_t check(hid_t id, const std::string& what) {
  if (id < 0) throw Error(what);
  return id;
}

void write_string_attr(hid_t obj, const char* name, const std::string& value) {
  H5 type(H5Tcopy(H5T_C_S1), H5Tclose);
  H5Tset_size(type, H5T_VARIABLE);
  H5Tset_cset(type, H5T_CSET_UTF8);
  H5 space(H5Screate(H5S_SCALAR), H5Sclose);
  H5 attr(check(H5Acreate2(obj, name, type, space, H5P_DEFAULT, H5P_DEFAULT),
                std::string("cannot create attribute ") + name),
          H5Aclose);
  const char* p = value.c_str();
  H5Awrite(attr, type, &p);
}

template <class T>
void write_scalar_attr(hid_t obj, const char* name, hid_t type, T value) {
  H5 space(H5Screate(H5S_SCALAR), H5Sclose);
  H5 attr(check(H5Acreate2(obj, name, type, space, H5P_DEFAULT, H5P_DEFAULT),
                std::string("cannot create attribute ") + name),
          H5Aclose);
  H5Awrite(attr, type, &value);
}

void write_int_array_attr(hid_t obj, const char* name, const std::vector<int64_t>& v) {
  hsize_t n = v.size();
  H5 space(n ? H5Screate_simple(1, &n, nullptr) : H5Screate(H5S_NULL), H5Sclose);
  H5 attr(check(H5Acreate2(obj, name, H5T_NATIVE_INT64, space, H5P_DEFAULT, H5P_DEFAULT), "cannot create attribute"),
          H5Aclose);
  if (n) H5Awrite(attr, H5T_NATIVE_INT64, v.data());
}

void write_dataset(hid_t loc, const char* name, hid_t mem_type, hid_t file_type, const std::vector<hsize_t>& dims,
                   const void* data, bool compress) {
  H5 space(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr), H5Sclose);
  H5 dcpl(H5Pcreate(H5P_DATASET_CREATE), H5Pclose);
  if (compress && dims[0] > 0) {
    std::vector<hsize_t> chunk = dims;
    chunk[0] = std::min<hsize_t>(dims[0], 16);  // 16 frames of 96x96x3: ~440 KB chunks
    H5Pset_chunk(dcpl, static_cast<int>(chunk.size()), chunk.data());
    H5Pset_shuffle(dcpl);
    H5Pset_deflate(dcpl, 1);
  }
  H5 ds(check(H5Dcreate2(loc, name, file_type, space, H5P_DEFAULT, dcpl, H5P_DEFAULT),
              std::string("cannot create dataset ") + name),
        H5Dclose);
  if (dims[0] > 0 && H5Dwrite(ds, mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data) < 0)
    throw Error(std::string("cannot write dataset ") + name);
}

hid_t native(DType t) { return t == DType::UInt8 ? H5T_NATIVE_UINT8 : H5T_NATIVE_FLOAT; }

}  // namespace

// --- Transitions -------------------------------------------------------------------------------

Transitions::Transitions(ObservationSpace space, std::vector<std::string> parts, int64_t action_dim)
    : parts_(std::move(parts)), action_dim_(action_dim) {
  if (parts_.empty()) parts_ = space.names();
  for (const auto& p : parts_) space_.parts.push_back(space.at(p));
  data_.resize(parts_.size());
}

int Transitions::index(const std::string& name) const {
  for (std::size_t i = 0; i < parts_.size(); ++i)
    if (parts_[i] == name) return static_cast<int>(i);
  std::string known;
  for (const auto& p : parts_) known += " " + p;
  throw Error("transitions hold no observation part '" + name + "' (stored:" + known + ")");
}

const uint8_t* Transitions::part(const std::string& name) const { return data_[index(name)].data(); }
std::size_t Transitions::part_bytes(const std::string& name) const { return space_.parts[index(name)].box.bytes(); }

void Transitions::reserve(int64_t n) {
  for (std::size_t i = 0; i < parts_.size(); ++i)
    data_[i].reserve(space_.parts[i].box.bytes() * static_cast<std::size_t>(n));
  actions_.reserve(static_cast<std::size_t>(n * action_dim_));
}

void Transitions::add(const Observation& obs, std::span<const float> label) {
  if (static_cast<int64_t>(label.size()) != action_dim_)
    throw Error("transition label has " + std::to_string(label.size()) + " values, expected " +
                std::to_string(action_dim_));
  for (std::size_t i = 0; i < parts_.size(); ++i) {
    int k = obs.index(parts_[i]);
    if (k < 0) throw Error("observation lacks part '" + parts_[i] + "'");
    const uint8_t* p = obs.bytes(k);
    data_[i].insert(data_[i].end(), p, p + space_.parts[i].box.bytes());
  }
  actions_.insert(actions_.end(), label.begin(), label.end());
  ++n_;
}

void Transitions::append(const Transitions& o) {
  if (o.parts_ != parts_ || o.action_dim_ != action_dim_)
    throw Error("cannot append transitions with other parts or actions");
  for (std::size_t i = 0; i < parts_.size(); ++i) data_[i].insert(data_[i].end(), o.data_[i].begin(), o.data_[i].end());
  actions_.insert(actions_.end(), o.actions_.begin(), o.actions_.end());
  n_ += o.n_;
}

void Transitions::gather(const std::vector<int64_t>& rows, ObservationBatch& out, std::vector<float>* labels) const {
  if (out.size() != static_cast<int64_t>(rows.size()) || out.space().parts.size() != parts_.size())
    out = ObservationBatch(space_, static_cast<int64_t>(rows.size()));
  for (std::size_t i = 0; i < parts_.size(); ++i) {
    std::size_t b = space_.parts[i].box.bytes();
    uint8_t* dst = out.part_data(static_cast<int>(i));
    for (std::size_t r = 0; r < rows.size(); ++r)
      std::memcpy(dst + r * b, data_[i].data() + static_cast<std::size_t>(rows[r]) * b, b);
  }
  if (labels) {
    labels->resize(rows.size() * static_cast<std::size_t>(action_dim_));
    for (std::size_t r = 0; r < rows.size(); ++r)
      std::memcpy(labels->data() + r * action_dim_, actions_.data() + rows[r] * action_dim_,
                  sizeof(float) * action_dim_);
  }
}

// --- DatasetWriter -----------------------------------------------------------------------------

struct DatasetWriter::Impl {
  std::filesystem::path path;
  AtomicFile out;
  H5 file;
  ObservationSpace space;
  ActionSpace actions;
  DatasetMeta meta;
  std::vector<std::string> parts;
  bool store_taken;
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
  Impl(const std::filesystem::path& p) : path(p), out(p) {}
};

DatasetWriter::DatasetWriter(const std::filesystem::path& path, const ObservationSpace& space,
                             const ActionSpace& actions, const DatasetMeta& meta, std::vector<std::string> parts,
                             bool store_taken)
    : impl_(std::make_unique<Impl>(path)) {
  quiet_hdf5();
  auto& m = *impl_;
  m.space = space;
  m.actions = actions;
  m.meta = meta;
  m.parts = parts.empty() ? space.names() : std::move(parts);
  for (const auto& p : m.parts) space.at(p);
  m.store_taken = store_taken;
  m.file = H5(check(H5Fcreate(m.out.temp_path().c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT),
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
  m.obs.assign(w.parts.size(), {});
  m.labels.clear(), m.taken.clear(), m.rewards.clear(), m.term.clear(), m.trunc.clear();
  return h;
}

void DatasetWriter::add_step(int episode, const Observation& obs, std::span<const float> label, double reward,
                             bool terminated, bool truncated, std::span<const float> taken) {
  auto& w = *impl_;
  auto& m = w.get(episode);
  if (static_cast<int64_t>(label.size()) != w.actions.dim()) throw Error("dataset: label of the wrong size");
  for (std::size_t i = 0; i < w.parts.size(); ++i) {
    int k = obs.index(w.parts[i]);
    const uint8_t* p = obs.bytes(k);
    m.obs[i].insert(m.obs[i].end(), p, p + w.space.at(w.parts[i]).box.bytes());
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
    const uint8_t* p = final_obs.bytes(final_obs.index(w.parts[i]));
    m.obs[i].insert(m.obs[i].end(), p, p + w.space.at(w.parts[i]).box.bytes());
  }
  const auto T = static_cast<hsize_t>(m.rewards.size());
  char name[32];
  std::snprintf(name, sizeof name, "episode_%06lld", static_cast<long long>(w.episodes));
  const std::string where = w.path.string() + ": " + name;
  H5 g(check(H5Gcreate2(w.file, name, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), where + ": cannot create group"),
       H5Gclose);
  H5 og(check(H5Gcreate2(g, "observations", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), where + ": cannot create group"),
        H5Gclose);
  for (std::size_t i = 0; i < w.parts.size(); ++i) {
    const Box& b = w.space.at(w.parts[i]).box;
    std::vector<hsize_t> dims = {T + 1};
    for (auto d : b.shape) dims.push_back(static_cast<hsize_t>(d));
    write_dataset(og, w.parts[i].c_str(), native(b.dtype), b.dtype == DType::UInt8 ? H5T_STD_U8LE : H5T_IEEE_F32LE,
                  dims, m.obs[i].data(), b.dtype == DType::UInt8);
  }
  const auto dim = static_cast<hsize_t>(w.actions.dim());
  write_dataset(g, "actions", H5T_NATIVE_FLOAT, H5T_IEEE_F32LE, {T, dim}, m.labels.data(), false);
  if (w.store_taken)
    write_dataset(g, "actions_taken", H5T_NATIVE_FLOAT, H5T_IEEE_F32LE, {T, dim}, m.taken.data(), false);
  write_dataset(g, "rewards", H5T_NATIVE_DOUBLE, H5T_IEEE_F64LE, {T}, m.rewards.data(), false);
  write_dataset(g, "terminations", H5T_NATIVE_UINT8, H5T_STD_U8LE, {T}, m.term.data(), false);
  write_dataset(g, "truncations", H5T_NATIVE_UINT8, H5T_STD_U8LE, {T}, m.trunc.data(), false);
  double ret = 0;
  for (double r : m.rewards) ret += r;
  write_scalar_attr<int64_t>(g, "seed", H5T_NATIVE_INT64, m.seed);
  write_scalar_attr<int64_t>(g, "length", H5T_NATIVE_INT64, static_cast<int64_t>(T));
  write_scalar_attr<double>(g, "return", H5T_NATIVE_DOUBLE, ret);
  write_scalar_attr<uint8_t>(g, "terminated", H5T_NATIVE_UINT8, T ? m.term.back() : 0);
  write_scalar_attr<uint8_t>(g, "truncated", H5T_NATIVE_UINT8, T ? m.trunc.back() : 0);
  w.seeds.push_back(m.seed);
  w.total += static_cast<int64_t>(T);
  ++w.episodes;
  m = Impl::Pending{};  // frees the episode's buffers
}

void DatasetWriter::commit() {
  auto& m = *impl_;
  for (const auto& p : m.pending)
    if (p.open) throw Error("dataset: commit with an episode still open");
  write_string_attr(m.file, "format", kFormat);
  write_string_attr(m.file, "spaces", spaces_to_json(m.space, m.actions));
  write_string_attr(m.file, "env", m.meta.env);
  write_string_attr(m.file, "source", m.meta.source);
  write_int_array_attr(m.file, "seeds", m.seeds);
  write_scalar_attr<int64_t>(m.file, "num_episodes", H5T_NATIVE_INT64, m.episodes);
  write_scalar_attr<int64_t>(m.file, "total_steps", H5T_NATIVE_INT64, m.total);
  std::string parts;
  for (const auto& p : m.parts) parts += (parts.empty() ? "" : ",") + p;
  write_string_attr(m.file, "observation_parts", parts);
  if (H5Fflush(m.file, H5F_SCOPE_GLOBAL) < 0) throw Error(m.path.string() + ": cannot flush the HDF5 file");
  m.file.reset();
  m.out.commit();
}

// --- Dataset::load ------------------------------------------------------------------------------

namespace {

struct Reader {
  std::string file;
  std::string read_string_attr(hid_t obj, const char* name, const std::string& where) {
    if (H5Aexists(obj, name) <= 0) throw Error(file + ": " + where + "missing attribute '" + name + "'");
    H5 attr(H5Aopen(obj, name, H5P_DEFAULT), H5Aclose);
    H5 type(H5Aget_type(attr), H5Tclose);
    if (H5Tget_class(type) != H5T_STRING) throw Error(file + ": " + where + "attribute '" + name + "' is not a string");
    H5 mem(H5Tcopy(H5T_C_S1), H5Tclose);
    H5Tset_size(mem, H5T_VARIABLE);
    H5Tset_cset(mem, H5T_CSET_UTF8);
    char* p = nullptr;
    if (H5Aread(attr, mem, &p) < 0 || !p) throw Error(file + ": " + where + "cannot read attribute '" + name + "'");
    std::string s(p);
    H5free_memory(p);
    return s;
  }
  template <class T>
  T read_scalar_attr(hid_t obj, const char* name, hid_t type, const std::string& where) {
    if (H5Aexists(obj, name) <= 0) throw Error(file + ": " + where + "missing attribute '" + name + "'");
    H5 attr(H5Aopen(obj, name, H5P_DEFAULT), H5Aclose);
    T v{};
    if (H5Aread(attr, type, &v) < 0) throw Error(file + ": " + where + "cannot read attribute '" + name + "'");
    return v;
  }
  // Reads a dataset into `out` (resized to fit) after checking its shape, and that the file
  // stores enough bytes for it (a crafted header may declare any extent; even gzip stores more than
  // 1/4096 of the data), so nothing is allocated for data the file cannot hold. Returns false
  // only if optional and absent.
  template <class T>
  bool read(hid_t loc, const char* name, hid_t mem_type, const std::vector<hsize_t>& dims, std::vector<T>& out,
            const std::string& where, std::size_t elem_bytes = sizeof(T), bool optional = false) {
    if (H5Lexists(loc, name, H5P_DEFAULT) <= 0) {
      if (optional) return false;
      throw Error(file + ": " + where + "missing dataset '" + name + "'");
    }
    H5 ds(H5Dopen2(loc, name, H5P_DEFAULT), H5Dclose);
    if (ds < 0) throw Error(file + ": " + where + "cannot open dataset '" + name + "'");
    H5 space(H5Dget_space(ds), H5Sclose);
    int rank = H5Sget_simple_extent_ndims(space);
    std::vector<hsize_t> got(static_cast<std::size_t>(std::max(rank, 0)));
    if (rank > 0) H5Sget_simple_extent_dims(space, got.data(), nullptr);
    auto str = [](const std::vector<hsize_t>& d) {
      std::string s = "(";
      for (std::size_t i = 0; i < d.size(); ++i) s += (i ? ", " : "") + std::to_string(d[i]);
      return s + ")";
    };
    if (got != dims)
      throw Error(file + ": " + where + "dataset '" + name + "' has shape " + str(got) + ", expected " + str(dims));
    if (H5Tget_size(mem_type) != elem_bytes) throw Error(file + ": internal: element size mismatch");
    unsigned __int128 bytes = elem_bytes;
    for (auto d : dims) bytes = std::min<unsigned __int128>(bytes * d, static_cast<unsigned __int128>(1) << 80);
    const unsigned __int128 stored = H5Dget_storage_size(ds);
    if (bytes > 0 && (bytes > (std::size_t{1} << 40) || stored * 4096 + 4096 < bytes))
      throw Error(file + ": " + where + "dataset '" + name + "' of shape " + str(dims) + " holds only " +
                  std::to_string(static_cast<uint64_t>(stored)) + " bytes (truncated or corrupt file?)");
    out.resize(static_cast<std::size_t>(bytes / sizeof(T)));
    if (dims[0] > 0 && H5Dread(ds, mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data()) < 0)
      throw Error(file + ": " + where + "cannot read dataset '" + name + "' (truncated or corrupt file?)");
    return true;
  }
};

}  // namespace

Dataset Dataset::load_in_process(const std::filesystem::path& path, const std::vector<std::string>& want) {
  quiet_hdf5();
  Reader rd{path.string()};
  if (!entry_exists(path)) throw Error(rd.file + ": dataset file does not exist");
  check_input_file(path);  // HDF5 would block on a FIFO and read a device without end
  if (H5Fis_hdf5(path.c_str()) <= 0) throw Error(rd.file + ": not an HDF5 file (or truncated)");
  H5 file(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
  if (file < 0) throw Error(rd.file + ": cannot open the HDF5 file (truncated or corrupt?)");
  if (H5Aexists(file, "format") <= 0 || rd.read_string_attr(file, "format", "") != kFormat)
    throw Error(rd.file + ": not a dataset of this framework (attribute format != '" + std::string(kFormat) + "')");
  Dataset d;
  try {
    spaces_from_json(rd.read_string_attr(file, "spaces", ""), d.obs_, d.act_);
  } catch (const std::exception& e) {
    throw Error(rd.file + ": corrupt 'spaces' attribute: " + e.what());
  }
  d.meta_.env = rd.read_string_attr(file, "env", "");
  d.meta_.source = rd.read_string_attr(file, "source", "");
  std::string stored = rd.read_string_attr(file, "observation_parts", "");
  std::vector<std::string> stored_parts;
  for (std::size_t a = 0; a <= stored.size();) {
    auto b = stored.find(',', a);
    if (b == std::string::npos) b = stored.size();
    if (b > a) stored_parts.push_back(stored.substr(a, b - a));
    a = b + 1;
  }
  for (std::size_t i = 0; i < stored_parts.size(); ++i) {
    if (!d.obs_.find(stored_parts[i]))
      throw Error(rd.file + ": observation_parts names '" + printable(stored_parts[i]) +
                  "', which is not a part of the observation space " + d.obs_.str());
    if (std::find(stored_parts.begin(), stored_parts.begin() + i, stored_parts[i]) != stored_parts.begin() + i)
      throw Error(rd.file + ": observation_parts names '" + printable(stored_parts[i]) + "' twice");
  }
  std::vector<std::string> parts = want.empty() ? stored_parts : want;
  for (const auto& p : parts)
    if (std::find(stored_parts.begin(), stored_parts.end(), p) == stored_parts.end())
      throw Error(rd.file + ": the dataset does not store observation part '" + p + "' (it has: " + stored + ")");
  const auto n_ep = rd.read_scalar_attr<int64_t>(file, "num_episodes", H5T_NATIVE_INT64, "");
  const auto total = rd.read_scalar_attr<int64_t>(file, "total_steps", H5T_NATIVE_INT64, "");
  if (n_ep < 0 || total < 0)
    throw Error(rd.file + ": negative num_episodes (" + std::to_string(n_ep) + ") or total_steps (" +
                std::to_string(total) + ")");
  const auto dim = static_cast<hsize_t>(d.act_.dim());
  d.transitions_ = Transitions(d.obs_, parts, d.act_.dim());
  {
    // total_steps is only a hint for the allocation: at most 256 MiB are reserved up front.
    std::size_t step_bytes = dim * sizeof(float);
    for (const auto& p : parts) step_bytes += d.obs_.at(p).box.bytes();
    d.transitions_.reserve(
        std::min<int64_t>(total, static_cast<int64_t>((std::size_t{1} << 28) / std::max<std::size_t>(step_bytes, 1))));
  }
  ObservationBatch one(d.obs_, 1);
  std::vector<uint8_t> buf;
  std::vector<float> labels;
  for (int64_t e = 0; e < n_ep; ++e) {
    char name[32];
    std::snprintf(name, sizeof name, "episode_%06lld", static_cast<long long>(e));
    std::string where = std::string(name) + ": ";
    if (H5Lexists(file, name, H5P_DEFAULT) <= 0)
      throw Error(rd.file + ": missing group '" + name + "' (truncated file?)");
    H5 g(H5Gopen2(file, name, H5P_DEFAULT), H5Gclose);
    DatasetEpisode ep;
    ep.seed = rd.read_scalar_attr<int64_t>(g, "seed", H5T_NATIVE_INT64, where);
    ep.length = rd.read_scalar_attr<int64_t>(g, "length", H5T_NATIVE_INT64, where);
    ep.ret = rd.read_scalar_attr<double>(g, "return", H5T_NATIVE_DOUBLE, where);
    ep.terminated = rd.read_scalar_attr<uint8_t>(g, "terminated", H5T_NATIVE_UINT8, where);
    ep.truncated = rd.read_scalar_attr<uint8_t>(g, "truncated", H5T_NATIVE_UINT8, where);
    if (ep.length < 0 || ep.length > total - d.transitions_.size())
      throw Error(rd.file + ": " + where + "length " + std::to_string(ep.length) +
                  " is negative or beyond total_steps (" + std::to_string(total) + ")");
    const auto T = static_cast<hsize_t>(ep.length);
    rd.read(g, "actions", H5T_NATIVE_FLOAT, {T, dim}, labels, where);
    std::vector<double> rewards;
    rd.read(g, "rewards", H5T_NATIVE_DOUBLE, {T}, rewards, where);
    std::vector<uint8_t> flags;
    rd.read(g, "terminations", H5T_NATIVE_UINT8, {T}, flags, where);
    rd.read(g, "truncations", H5T_NATIVE_UINT8, {T}, flags, where);
    H5 og(H5Gopen2(g, "observations", H5P_DEFAULT), H5Gclose);
    if (og < 0) throw Error(rd.file + ": " + where + "missing group 'observations'");
    std::vector<std::vector<uint8_t>> obs(parts.size());
    for (std::size_t i = 0; i < parts.size(); ++i) {
      const Box& b = d.obs_.at(parts[i]).box;
      std::vector<hsize_t> dims = {T + 1};
      for (auto s : b.shape) dims.push_back(static_cast<hsize_t>(s));
      rd.read(og, parts[i].c_str(), native(b.dtype), dims, obs[i], where + "observations/", dtype_size(b.dtype));
    }
    int64_t begin = d.transitions_.size();
    Observation view = one.at(0);
    for (hsize_t t = 0; t < T; ++t) {
      for (std::size_t i = 0; i < parts.size(); ++i) {
        std::size_t b = d.obs_.at(parts[i]).box.bytes();
        std::memcpy(view.bytes(view.index(parts[i])), obs[i].data() + t * b, b);
      }
      d.transitions_.add(view, std::span<const float>(labels.data() + t * dim, dim));
    }
    d.rows_.emplace_back(begin, d.transitions_.size());
    d.meta_.seeds.push_back(ep.seed);
    d.episodes_.push_back(ep);
  }
  if (d.transitions_.size() != total)
    throw Error(rd.file + ": total_steps says " + std::to_string(total) + " but the episodes hold " +
                std::to_string(d.transitions_.size()));
  return d;
}

}  // namespace il
