// Reading datasets of both layouts (il/dataset.h): DatasetSource opens and validates one, episode
// by episode; Dataset::load_in_process keeps the transitions of the requested parts.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <nlohmann/json.hpp>

#include "dataset_source.h"
#include "hdf5_util.h"
#include "il/checkpoint.h"
#include "il/error.h"
#include "il/files.h"
#include "minari_spaces.h"

namespace il::detail {

namespace fs = std::filesystem;
using h5::H5;
using nlohmann::json;

namespace {

const char* kOldFormat = "il-dataset-1";
constexpr std::uintmax_t kMaxMetadataBytes = std::uintmax_t{64} << 20;  // pixel-space bounds: ~0.2 MB
constexpr int64_t kMaxEpisodes = int64_t{1} << 31;

std::vector<std::string> split_parts(const std::string& s) {
  std::vector<std::string> v;
  for (std::size_t a = 0; a <= s.size();) {
    auto b = s.find(',', a);
    if (b == std::string::npos) b = s.size();
    if (b > a) v.push_back(s.substr(a, b - a));
    a = b + 1;
  }
  return v;
}

std::vector<hsize_t> rows_of(hsize_t rows, const std::vector<int64_t>& shape) {
  std::vector<hsize_t> d = {rows};
  for (auto s : shape) d.push_back(static_cast<hsize_t>(s));
  return d;
}

}  // namespace

struct DatasetSource::Impl {
  DatasetLayout layout = DatasetLayout::SingleFile;
  h5::Reader rd;
  H5 file;
  ObservationSpace space;
  ActionSpace actions;
  DatasetMeta meta;
  std::vector<std::string> stored, parts;
  int64_t episodes = 0, total = 0, steps = 0, next = 0;
  bool dict_obs = true, jpeg = false;

  void open_hdf5(const fs::path& p) {
    h5::quiet();
    rd.file = p.string();
    if (!entry_exists(p)) throw Error(rd.file + ": dataset file does not exist");
    check_input_file(p);  // HDF5 would block on a FIFO and read a device without end
    if (H5Fis_hdf5(p.c_str()) <= 0) throw Error(rd.file + ": not an HDF5 file (or truncated)");
    file = H5(H5Fopen(p.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
    if (file < 0) throw Error(rd.file + ": cannot open the HDF5 file (truncated or corrupt?)");
  }

  void choose_parts(const std::vector<std::string>& want, const std::string& stored_text) {
    parts = want.empty() ? stored : want;
    for (const auto& p : parts)
      if (std::find(stored.begin(), stored.end(), p) == stored.end())
        throw Error(rd.file + ": the dataset does not store observation part '" + printable(p) +
                    "' (it has: " + stored_text + ")");
  }

  void open_old(const fs::path& p, const std::vector<std::string>& want) {
    open_hdf5(p);
    if (!rd.has_attr(file, "format") || rd.string_attr(file, "format", "") != kOldFormat)
      throw Error(rd.file + ": not a dataset of this framework (attribute format != '" + std::string(kOldFormat) +
                  "', and no Minari metadata.json beside it)");
    try {
      spaces_from_json(rd.string_attr(file, "spaces", ""), space, actions);
    } catch (const std::exception& e) {
      throw Error(rd.file + ": corrupt 'spaces' attribute: " + e.what());
    }
    meta.layout = DatasetLayout::SingleFile;
    meta.env = rd.string_attr(file, "env", "");
    meta.source = rd.string_attr(file, "source", "");
    const std::string text = rd.string_attr(file, "observation_parts", "");
    stored = split_parts(text);
    for (std::size_t i = 0; i < stored.size(); ++i) {
      if (!space.find(stored[i]))
        throw Error(rd.file + ": observation_parts names '" + printable(stored[i]) +
                    "', which is not a part of the observation space " + space.str());
      if (std::find(stored.begin(), stored.begin() + i, stored[i]) != stored.begin() + i)
        throw Error(rd.file + ": observation_parts names '" + printable(stored[i]) + "' twice");
    }
    choose_parts(want, text);
    episodes = rd.scalar_attr<int64_t>(file, "num_episodes", H5T_NATIVE_INT64, "");
    total = rd.scalar_attr<int64_t>(file, "total_steps", H5T_NATIVE_INT64, "");
  }

  void open_minari(const fs::path& data_dir, const std::vector<std::string>& want) {
    const fs::path mpath = data_dir / "metadata.json";
    const std::string mname = mpath.string();
    json m = json::parse(minari::python_json_to_strict(read_file(mpath, kMaxMetadataBytes)), nullptr, false);
    if (m.is_discarded() || !m.is_object()) throw Error(mname + ": not a JSON object");
    auto str = [&](const char* key, bool required) -> std::string {
      auto it = m.find(key);
      if (it == m.end()) {
        if (required) throw Error(mname + ": missing key '" + key + "'");
        return "";
      }
      if (!it->is_string()) throw Error(mname + ": '" + key + "' is not a string");
      return it->get<std::string>();
    };
    auto count = [&](const char* key, int64_t cap) {
      auto it = m.find(key);
      if (it == m.end()) throw Error(mname + ": missing key '" + key + "'");
      if (!it->is_number_integer() || it->get<int64_t>() < 0 || it->get<int64_t>() > cap)
        throw Error(mname + ": '" + key + "' is " + it->dump() + ", expected an integer in [0, " + std::to_string(cap) +
                    "]");
      return it->get<int64_t>();
    };
    const std::string format = str("data_format", true);
    if (format != "hdf5")
      throw Error(mname + ": data_format '" + printable(format) + "' is not supported (only Minari's 'hdf5')");
    try {
      space = minari::parse_observation_space(str("observation_space", true), dict_obs);
      actions = minari::parse_action_space(str("action_space", true));
    } catch (const Error& e) {
      throw Error(mname + ": " + e.what());
    }
    if (auto it = m.find("jpeg_encoding"); it != m.end()) {
      if (!it->is_boolean()) throw Error(mname + ": 'jpeg_encoding' is not true or false");
      jpeg = it->get<bool>();
    } else {
      jpeg = true;  // Minari's default
    }
    episodes = count("total_episodes", kMaxEpisodes);
    total = count("total_steps", int64_t{1} << 40);
    meta.layout = DatasetLayout::Minari;
    meta.dataset_id = str("dataset_id", false);
    meta.algorithm = str("algorithm_name", false);
    meta.env = str("il_env", false);
    meta.source = str("il_source", false);
    stored = space.names();
    std::string text;
    for (const auto& s : stored) text += (text.empty() ? "" : ", ") + s;
    choose_parts(want, text);
    open_hdf5(data_dir / "main_data.hdf5");
  }

  void resolve(const fs::path& path, const std::vector<std::string>& want) {
    if (!entry_exists(path)) throw Error(path.string() + ": dataset does not exist");
    if (special_file_kind(path) == "a directory") {
      if (entry_exists(path / "data" / "metadata.json")) return open_minari(path / "data", want);
      if (entry_exists(path / "metadata.json")) return open_minari(path, want);
      throw Error(path.string() + ": cannot read: it is a directory, but not a Minari dataset (no data/metadata.json)");
    }
    check_input_file(path);
    if (path.filename() == "main_data.hdf5" && entry_exists(path.parent_path() / "metadata.json"))
      return open_minari(path.parent_path(), want);
    open_old(path, want);
  }

  void read_old(int64_t e, StoredEpisode& ep) {
    char name[32];
    std::snprintf(name, sizeof name, "episode_%06lld", static_cast<long long>(e));
    const std::string where = std::string(name) + ": ";
    if (!rd.has_link(file, name)) throw Error(rd.file + ": missing group '" + name + "' (truncated file?)");
    H5 g = rd.open_group(file, name, "");
    ep.seed = rd.scalar_attr<int64_t>(g, "seed", H5T_NATIVE_INT64, where);
    ep.length = rd.scalar_attr<int64_t>(g, "length", H5T_NATIVE_INT64, where);
    check_length(ep.length, where);
    const auto T = static_cast<hsize_t>(ep.length), dim = static_cast<hsize_t>(actions.dim());
    rd.read(g, "actions", H5T_NATIVE_FLOAT, {T, dim}, ep.labels, where);
    if (!rd.read(g, "actions_taken", H5T_NATIVE_FLOAT, {T, dim}, ep.actions, where, sizeof(float), true)) {
      ep.actions.swap(ep.labels);  // both buffers stay for the next episode
      ep.labels.clear();
    }
    rd.read(g, "rewards", H5T_NATIVE_DOUBLE, {T}, ep.rewards, where);
    rd.read(g, "terminations", H5T_NATIVE_UINT8, {T}, ep.term, where);
    rd.read(g, "truncations", H5T_NATIVE_UINT8, {T}, ep.trunc, where);
    H5 og = rd.open_group(g, "observations", where);
    ep.obs.resize(parts.size());
    for (std::size_t i = 0; i < parts.size(); ++i) {
      const Box& b = space.at(parts[i]).box;
      rd.read(og, parts[i].c_str(), b.dtype == DType::UInt8 ? H5T_NATIVE_UINT8 : H5T_NATIVE_FLOAT,
              rows_of(T + 1, b.shape), ep.obs[i], where + "observations/", dtype_size(b.dtype));
    }
  }

  void read_minari(int64_t e, StoredEpisode& ep) {
    const std::string name = "episode_" + std::to_string(e);
    const std::string where = name + ": ";
    if (!rd.has_link(file, name.c_str()))
      throw Error(rd.file + ": missing group '" + name + "' (metadata.json says total_episodes " +
                  std::to_string(episodes) + "; truncated file?)");
    H5 g = rd.open_group(file, name.c_str(), "");
    ep.seed = rd.has_attr(g, "seed") ? rd.seed_attr(g, "seed", where) : 0;
    ep.labels.clear();  // an episode without infos/expert_actions has none
    if (rd.has_attr(g, "total_steps")) {
      ep.length = rd.scalar_attr<int64_t>(g, "total_steps", H5T_NATIVE_INT64, where);
    } else {
      const auto d = rd.extent(g, "rewards");
      if (d.size() != 1) throw Error(rd.file + ": " + where + "missing attribute 'total_steps' and dataset 'rewards'");
      ep.length = static_cast<int64_t>(std::min<hsize_t>(d[0], hsize_t{1} << 40));
    }
    check_length(ep.length, where);
    const auto T = static_cast<hsize_t>(ep.length);
    const auto act_dims = actions.discrete ? std::vector<hsize_t>{T} : rows_of(T, actions.box.shape);
    rd.read(g, "actions", H5T_NATIVE_FLOAT, act_dims, ep.actions, where);
    rd.read(g, "rewards", H5T_NATIVE_DOUBLE, {T}, ep.rewards, where);
    rd.read(g, "terminations", H5T_NATIVE_UINT8, {T}, ep.term, where);
    rd.read(g, "truncations", H5T_NATIVE_UINT8, {T}, ep.trunc, where);
    if (rd.is_group(g, "infos")) {
      H5 ig = rd.open_group(g, "infos", where);
      auto dims = act_dims;
      dims[0] = T + 1;
      if (rd.read(ig, "expert_actions", H5T_NATIVE_FLOAT, dims, ep.labels, where + "infos/", sizeof(float), true))
        ep.labels.resize(static_cast<std::size_t>(T) * static_cast<std::size_t>(actions.dim()));  // no final label
    }
    ep.obs.resize(parts.size());
    H5 og;
    if (dict_obs) og = rd.open_group(g, "observations", where);
    for (std::size_t i = 0; i < parts.size(); ++i) {
      const Box& b = space.at(parts[i]).box;
      hid_t loc = dict_obs ? hid_t(og) : hid_t(g);
      const char* key = dict_obs ? parts[i].c_str() : "observations";
      const std::string at = where + (dict_obs ? "observations/" : "");
      const auto dims = rows_of(T + 1, b.shape);
      if (jpeg && minari::is_image_space(b)) {
        bool vlen = false;
        if (const auto got = rd.extent(loc, key, &vlen); vlen || (!got.empty() && got != dims))
          throw Error(rd.file + ": " + at + "'" + parts[i] +
                      "' holds JPEG-encoded images (metadata.json: jpeg_encoding is not false), which this "
                      "framework cannot decode; write the dataset with Minari's jpeg_encoding=False");
      }
      rd.read(loc, key, b.dtype == DType::UInt8 ? H5T_NATIVE_UINT8 : H5T_NATIVE_FLOAT, dims, ep.obs[i], at,
              dtype_size(b.dtype));
    }
  }

  void check_length(int64_t length, const std::string& where) const {
    if (length < 0 || length > total - steps)
      throw Error(rd.file + ": " + where + "length " + std::to_string(length) + " is negative or beyond total_steps (" +
                  std::to_string(total) + ")");
  }
};

DatasetSource::DatasetSource(const fs::path& path, const std::vector<std::string>& want)
    : impl_(std::make_unique<Impl>()) {
  impl_->resolve(path, want);
  if (impl_->episodes < 0 || impl_->total < 0)
    throw Error(impl_->rd.file + ": negative episode count (" + std::to_string(impl_->episodes) + ") or total_steps (" +
                std::to_string(impl_->total) + ")");
}

DatasetSource::~DatasetSource() = default;
DatasetLayout DatasetSource::layout() const { return impl_->meta.layout; }
const std::string& DatasetSource::file() const { return impl_->rd.file; }
const ObservationSpace& DatasetSource::space() const { return impl_->space; }
const ActionSpace& DatasetSource::actions() const { return impl_->actions; }
const DatasetMeta& DatasetSource::meta() const { return impl_->meta; }
const std::vector<std::string>& DatasetSource::parts() const { return impl_->parts; }
int64_t DatasetSource::episodes() const { return impl_->episodes; }
int64_t DatasetSource::total_steps() const { return impl_->total; }

StoredEpisode DatasetSource::read(int64_t e) {
  StoredEpisode ep;
  read(e, ep);
  return ep;
}

void DatasetSource::read(int64_t e, StoredEpisode& ep) {
  auto& m = *impl_;
  if (e != m.next) throw Error(m.rd.file + ": internal: episodes are read in order");
  if (m.meta.layout == DatasetLayout::Minari)
    m.read_minari(e, ep);
  else
    m.read_old(e, ep);
  m.steps += ep.length;
  ++m.next;
}

void DatasetSource::finish() const {
  if (impl_->steps != impl_->total)
    throw Error(impl_->rd.file + ": total_steps says " + std::to_string(impl_->total) + " but the episodes hold " +
                std::to_string(impl_->steps));
}

void for_each_episode(DatasetSource& src, const std::function<void(const StoredEpisode&, const DatasetEpisode&)>& fn) {
  StoredEpisode ep;
  for (int64_t e = 0; e < src.episodes(); ++e) {
    src.read(e, ep);
    DatasetEpisode info;
    info.seed = ep.seed;
    info.length = ep.length;
    for (double r : ep.rewards) info.ret += r;
    info.terminated = ep.length > 0 && ep.term.back();
    info.truncated = ep.length > 0 && ep.trunc.back();
    fn(ep, info);
  }
  src.finish();
}

void append_rows(Transitions& t, Observation& view, const std::vector<std::string>& names,
                 const std::vector<const char*>& parts, const std::vector<std::size_t>& row_bytes, const char* labels,
                 int64_t dim, int64_t length) {
  const auto label_bytes = sizeof(float) * static_cast<std::size_t>(dim);
  std::vector<float> label(static_cast<std::size_t>(dim));
  for (int64_t r = 0; r < length; ++r) {
    const auto at = static_cast<std::size_t>(r);
    for (std::size_t i = 0; i < names.size(); ++i)
      std::memcpy(view.bytes(view.index(names[i])), parts[i] + at * row_bytes[i], row_bytes[i]);
    std::memcpy(label.data(), labels + at * label_bytes, label_bytes);
    t.add(view, label);
  }
}

}  // namespace il::detail

namespace il {

Dataset Dataset::load_in_process(const std::filesystem::path& path, const std::vector<std::string>& want) {
  detail::DatasetSource src(path, want);
  Dataset d;
  d.obs_ = src.space();
  d.act_ = src.actions();
  d.meta_ = src.meta();
  const auto& parts = src.parts();
  const int64_t dim = d.act_.dim();
  d.transitions_ = Transitions(d.obs_, parts, dim);
  {
    // total_steps is only a hint for the allocation: at most 256 MiB are reserved up front.
    std::size_t step_bytes = static_cast<std::size_t>(dim) * sizeof(float);
    for (const auto& p : parts) step_bytes += d.obs_.at(p).box.bytes();
    d.transitions_.reserve(std::min<int64_t>(
        src.total_steps(), static_cast<int64_t>((std::size_t{1} << 28) / std::max<std::size_t>(step_bytes, 1))));
  }
  ObservationBatch one(d.obs_, 1);
  Observation view = one.at(0);
  std::vector<std::size_t> row_bytes;
  for (const auto& p : parts) row_bytes.push_back(d.obs_.at(p).box.bytes());
  detail::for_each_episode(src, [&](const detail::StoredEpisode& ep, const DatasetEpisode& info) {
    const std::vector<float>& labels = ep.labels.empty() ? ep.actions : ep.labels;
    const int64_t begin = d.transitions_.size();
    std::vector<const char*> rows_of;
    for (const auto& o : ep.obs) rows_of.push_back(reinterpret_cast<const char*>(o.data()));
    detail::append_rows(d.transitions_, view, parts, rows_of, row_bytes, reinterpret_cast<const char*>(labels.data()),
                        dim, ep.length);
    d.rows_.emplace_back(begin, d.transitions_.size());
    d.meta_.seeds.push_back(info.seed);
    d.episodes_.push_back(info);
  });
  return d;
}

}  // namespace il
