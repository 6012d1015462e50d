// Datasets in Minari's layout (il/dataset.h): the folder and key set Minari reads (checked against
// minari/dataset/_storages/hdf5_storage.py and minari_storage.py), round trips through the loader
// (given the folder, its data/ folder or main_data.hdf5), DAgger's executed actions vs expert
// labels, export of an old file, and clear errors for damaged or unsupported metadata.
#include <gtest/gtest.h>

#include <hdf5.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>

#include "dataset_sample.h"
#include "il/dataset.h"
#include "il_test/support.h"

namespace fs = std::filesystem;
using namespace il::test;
using nlohmann::json;

namespace {

il::ObservationSpace space() { return sample_space(); }
il::ActionSpace actions() { return sample_actions(); }

il::DatasetMeta meta(il::DatasetLayout layout = il::DatasetLayout::Minari) {
  il::DatasetMeta m;
  m.env = "plugin: point_mass\n";
  m.source = "plugin: expert\n";
  m.layout = layout;
  m.dataset_id = "test/sample-v0";
  m.algorithm = "collect";
  return m;
}

void write_sample(const fs::path& path, const il::DatasetMeta& m, bool taken = false) {
  il::test::write_sample_dataset(path, m, taken, /*growing_reward=*/true);
}

// The names of the links in an HDF5 group, and of an object's attributes.
std::set<std::string> links(hid_t g) {
  std::set<std::string> out;
  H5Literate(
      g, H5_INDEX_NAME, H5_ITER_INC, nullptr,
      [](hid_t, const char* name, const H5L_info_t*, void* op) -> herr_t {
        static_cast<std::set<std::string>*>(op)->insert(name);
        return 0;
      },
      &out);
  return out;
}
std::set<std::string> attrs(hid_t o) {
  std::set<std::string> out;
  H5Aiterate2(
      o, H5_INDEX_NAME, H5_ITER_INC, nullptr,
      [](hid_t, const char* name, const H5A_info_t*, void* op) -> herr_t {
        static_cast<std::set<std::string>*>(op)->insert(name);
        return 0;
      },
      &out);
  return out;
}
// "float32", "float64", "int64", "uint8", "bool" (h5py's enum) of a dataset, and its shape.
std::string dtype_of(hid_t loc, const char* name, std::vector<hsize_t>* shape = nullptr) {
  hid_t ds = H5Dopen2(loc, name, H5P_DEFAULT);
  if (ds < 0) return "missing";
  hid_t t = H5Dget_type(ds);
  std::string r = "other";
  if (H5Tget_class(t) == H5T_FLOAT) r = H5Tget_size(t) == 4 ? "float32" : "float64";
  if (H5Tget_class(t) == H5T_INTEGER)
    r = std::string(H5Tget_sign(t) == H5T_SGN_NONE ? "uint" : "int") + std::to_string(8 * H5Tget_size(t));
  if (H5Tget_class(t) == H5T_ENUM && H5Tget_nmembers(t) == 2) {
    char* f = H5Tget_member_name(t, 0);
    char* tr = H5Tget_member_name(t, 1);
    if (std::string(f) == "FALSE" && std::string(tr) == "TRUE" && H5Tget_size(t) == 1) r = "bool";
    H5free_memory(f);
    H5free_memory(tr);
  }
  if (shape) {
    hid_t sp = H5Dget_space(ds);
    shape->assign(static_cast<std::size_t>(H5Sget_simple_extent_ndims(sp)), 0);
    H5Sget_simple_extent_dims(sp, shape->data(), nullptr);
    H5Sclose(sp);
  }
  H5Tclose(t);
  H5Dclose(ds);
  return r;
}

std::string load_error(const fs::path& p) {
  try {
    il::Dataset::load_in_process(p);
  } catch (const il::Error& e) {
    return e.what();
  }
  ADD_FAILURE() << "loaded " << p;
  return "";
}

json metadata(const fs::path& dir) { return json::parse(read_text(dir / "data" / "metadata.json")); }
void rewrite_metadata(const fs::path& dir, const json& m) { write_text(dir / "data" / "metadata.json", m.dump()); }

}  // namespace

TEST(DatasetMinari, FolderHoldsExactlyMinarisFiles) {
  TempDir d;
  write_sample(d.path / "ds", meta());
  std::set<std::string> files;
  for (const auto& e : fs::recursive_directory_iterator(d.path / "ds"))
    files.insert(fs::relative(e.path(), d.path / "ds").string());
  EXPECT_EQ(files, (std::set<std::string>{"data", "data/main_data.hdf5", "data/metadata.json"}));
  EXPECT_EQ(std::distance(fs::directory_iterator(d.path), fs::directory_iterator()), 1);  // no temporaries left
}

TEST(DatasetMinari, HdfKeysAttributesAndDtypesAreMinaris) {
  TempDir d;
  write_sample(d.path / "ds", meta());
  hid_t f = H5Fopen((d.path / "ds/data/main_data.hdf5").c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  EXPECT_EQ(links(f), (std::set<std::string>{"episode_0", "episode_1"}));  // nothing else at the root
  EXPECT_TRUE(attrs(f).empty());
  hid_t g = H5Gopen2(f, "episode_1", H5P_DEFAULT);
  EXPECT_EQ(links(g),
            (std::set<std::string>{"observations", "actions", "rewards", "terminations", "truncations", "infos"}));
  EXPECT_EQ(attrs(g), (std::set<std::string>{"id", "seed", "total_steps", "rewards_sum", "rewards_mean", "rewards_std",
                                             "rewards_max", "rewards_min"}));
  int64_t id = -1, steps = -1, seed = -1;
  double sum = 0;
  hid_t a = H5Aopen(g, "id", H5P_DEFAULT);
  H5Aread(a, H5T_NATIVE_INT64, &id), H5Aclose(a);
  a = H5Aopen(g, "total_steps", H5P_DEFAULT);
  H5Aread(a, H5T_NATIVE_INT64, &steps), H5Aclose(a);
  a = H5Aopen(g, "seed", H5P_DEFAULT);
  H5Aread(a, H5T_NATIVE_INT64, &seed), H5Aclose(a);
  a = H5Aopen(g, "rewards_sum", H5P_DEFAULT);
  H5Aread(a, H5T_NATIVE_DOUBLE, &sum), H5Aclose(a);
  EXPECT_EQ(id, 1);
  EXPECT_EQ(steps, 5);
  EXPECT_EQ(seed, 12);
  EXPECT_DOUBLE_EQ(sum, 0.5 * (0 + 1 + 2 + 3 + 4));
  std::vector<hsize_t> shape;
  EXPECT_EQ(dtype_of(g, "actions", &shape), "float32");
  EXPECT_EQ(shape, (std::vector<hsize_t>{5, 3}));
  EXPECT_EQ(dtype_of(g, "rewards", &shape), "float64");
  EXPECT_EQ(shape, (std::vector<hsize_t>{5}));
  EXPECT_EQ(dtype_of(g, "terminations"), "bool");
  EXPECT_EQ(dtype_of(g, "truncations"), "bool");
  hid_t og = H5Gopen2(g, "observations", H5P_DEFAULT);
  EXPECT_EQ(links(og), (std::set<std::string>{"pixels", "state"}));
  EXPECT_EQ(dtype_of(og, "pixels", &shape), "uint8");
  EXPECT_EQ(shape, (std::vector<hsize_t>{6, 4, 5, 3}));
  EXPECT_EQ(dtype_of(og, "state", &shape), "float32");
  EXPECT_EQ(shape, (std::vector<hsize_t>{6, 2}));
  hid_t ig = H5Gopen2(g, "infos", H5P_DEFAULT);
  EXPECT_TRUE(links(ig).empty());  // collect: the executed actions are the labels
  H5Gclose(ig), H5Gclose(og), H5Gclose(g), H5Fclose(f);
}

TEST(DatasetMinari, MetadataHoldsMinarisKeysAndSpaces) {
  TempDir d;
  write_sample(d.path / "ds", meta());
  json m = metadata(d.path / "ds");
  std::set<std::string> keys;
  for (auto it = m.begin(); it != m.end(); ++it) keys.insert(it.key());
  EXPECT_EQ(keys, (std::set<std::string>{"total_episodes", "total_steps", "data_format", "jpeg_encoding",
                                         "observation_space", "action_space", "dataset_id", "algorithm_name",
                                         "description", "minari_version", "dataset_size", "il_env", "il_source"}));
  EXPECT_EQ(m["total_episodes"], 2);
  EXPECT_EQ(m["total_steps"], 8);
  EXPECT_EQ(m["data_format"], "hdf5");
  EXPECT_EQ(m["jpeg_encoding"], false);
  EXPECT_EQ(m["dataset_id"], "test/sample-v0");
  EXPECT_EQ(m["il_env"], "plugin: point_mass\n");
  // The spaces are strings of Minari's space JSON, infinite bounds as Python's json writes them.
  const std::string obs = m["observation_space"].get<std::string>();
  EXPECT_EQ(obs.rfind("{\"type\": \"Dict\", \"subspaces\": {\"pixels\": {\"type\": \"Box\", \"dtype\": \"uint8\", "
                      "\"shape\": [4, 5, 3], \"low\": [[[0, 0, 0], ",
                      0),
            0u)
      << obs.substr(0, 200);
  EXPECT_NE(obs.find("\"state\": {\"type\": \"Box\", \"dtype\": \"float32\", \"shape\": [2], \"low\": [-Infinity, "
                     "-Infinity], \"high\": [Infinity, Infinity]}"),
            std::string::npos)
      << obs;
  EXPECT_EQ(m["action_space"],
            "{\"type\": \"Box\", \"dtype\": \"float32\", \"shape\": [3], \"low\": [-1.0, -1.0, -1.0], \"high\": "
            "[1.0, 1.0, 1.0]}");
}

TEST(DatasetMinari, RoundTripFromTheFolderItsDataFolderOrTheFile) {
  TempDir d;
  write_sample(d.path / "ds", meta());
  for (const fs::path& p : {d.path / "ds", d.path / "ds" / "data", d.path / "ds" / "data" / "main_data.hdf5"}) {
    SCOPED_TRACE(p.string());
    auto ds = il::Dataset::load(p);
    ASSERT_EQ(ds.episodes().size(), 2u);
    EXPECT_EQ(ds.meta().layout, il::DatasetLayout::Minari);
    EXPECT_EQ(ds.meta().dataset_id, "test/sample-v0");
    EXPECT_EQ(ds.meta().env, "plugin: point_mass\n");
    EXPECT_EQ(ds.episodes()[0].seed, 11);
    EXPECT_EQ(ds.episodes()[0].length, 3);
    EXPECT_TRUE(ds.episodes()[0].terminated);
    EXPECT_DOUBLE_EQ(ds.episodes()[0].ret, 3.0);
    EXPECT_TRUE(ds.episodes()[1].truncated);
    EXPECT_EQ(ds.observation_space().at("state").box.low_at(1), -INFINITY);
    EXPECT_EQ(ds.observation_space().at("pixels").box.high_at(59), 255.0f);
    const auto& t = ds.transitions();
    ASSERT_EQ(t.size(), 8);
    EXPECT_EQ(t.part("pixels")[60 * 4 + 7], static_cast<uint8_t>(50 + 1 + 7));  // episode 1, t = 1
    EXPECT_EQ(reinterpret_cast<const float*>(t.part("state"))[2 * 5 + 1], 2.0f);
    EXPECT_FLOAT_EQ(t.actions()[3 * 2], 0.2f);  // the label (= the executed action here)
    EXPECT_EQ(ds.episode_rows()[1], (std::pair<int64_t, int64_t>{3, 8}));
  }
  EXPECT_EQ(il::Dataset::load(d.path / "ds", {"state"}).transitions().parts(), std::vector<std::string>{"state"});
  EXPECT_THROW(il::Dataset::load(d.path / "ds", {"depth"}), il::Error);
}

TEST(DatasetMinari, DaggerStoresExecutedActionsAndExpertLabelsInInfos) {
  TempDir d;
  write_sample(d.path / "ds", meta(), true);
  hid_t f = H5Fopen((d.path / "ds/data/main_data.hdf5").c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  hid_t ig = H5Gopen2(f, "episode_0/infos", H5P_DEFAULT);
  std::vector<hsize_t> shape;
  EXPECT_EQ(dtype_of(ig, "expert_actions", &shape), "float32");
  EXPECT_EQ(shape, (std::vector<hsize_t>{4, 3}));  // T + 1 rows, aligned with the observations
  float e[12], a[9];
  hid_t ds = H5Dopen2(ig, "expert_actions", H5P_DEFAULT);
  H5Dread(ds, H5T_NATIVE_FLOAT, H5S_ALL, H5S_ALL, H5P_DEFAULT, e), H5Dclose(ds);
  ds = H5Dopen2(f, "episode_0/actions", H5P_DEFAULT);
  H5Dread(ds, H5T_NATIVE_FLOAT, H5S_ALL, H5S_ALL, H5P_DEFAULT, a), H5Dclose(ds);
  H5Gclose(ig), H5Fclose(f);
  EXPECT_FLOAT_EQ(e[3], 0.1f);    // the expert's label at t = 1
  EXPECT_FLOAT_EQ(a[3], 0.6f);    // what was executed at t = 1
  EXPECT_TRUE(std::isnan(e[9]));  // no label at the final state
  auto loaded = il::Dataset::load(d.path / "ds");
  EXPECT_FLOAT_EQ(loaded.transitions().actions()[3], 0.1f);  // training reads the labels
  // The old layout keeps them the other way round; the loader gives the same labels.
  write_sample(d.path / "old.h5", meta(il::DatasetLayout::SingleFile), true);
  EXPECT_FLOAT_EQ(il::Dataset::load(d.path / "old.h5").transitions().actions()[3], 0.1f);
}

TEST(DatasetMinari, ExportOfAnOldFileRoundTripsAndRefusesToOverwrite) {
  TempDir d;
  write_sample(d.path / "run" / "dagger" / "dagger_dataset.h5", meta(il::DatasetLayout::SingleFile), true);
  // A stage folder stands for the one dataset it holds.
  const fs::path out = il::export_minari_dataset(d.path / "run" / "dagger", "car_racing/pilot-v0", d.path / "root");
  EXPECT_EQ(out, d.path / "root" / "car_racing" / "pilot-v0");
  EXPECT_TRUE(fs::is_regular_file(d.path / "root" / "car_racing" / "namespace_metadata.json"));
  EXPECT_EQ(metadata(out)["dataset_id"], "car_racing/pilot-v0");
  auto a = il::Dataset::load(d.path / "run" / "dagger" / "dagger_dataset.h5");
  auto b = il::Dataset::load(out);
  ASSERT_EQ(a.transitions().size(), b.transitions().size());
  for (int64_t i = 0; i < a.transitions().size() * 3; ++i)
    ASSERT_EQ(a.transitions().actions()[i], b.transitions().actions()[i]) << i;
  for (const char* part : {"pixels", "state"})
    EXPECT_EQ(0, std::memcmp(a.transitions().part(part), b.transitions().part(part),
                             a.transitions().part_bytes(part) * static_cast<std::size_t>(a.transitions().size())));
  EXPECT_EQ(b.meta().source, "plugin: expert\n");
  hid_t f = H5Fopen((out / "data/main_data.hdf5").c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  EXPECT_EQ(dtype_of(f, "episode_1/infos/expert_actions"), "float32");
  H5Fclose(f);
  EXPECT_THROW(il::export_minari_dataset(d.path / "run" / "dagger", "car_racing/pilot-v0", d.path / "root"), il::Error);
  EXPECT_THROW(il::export_minari_dataset(d.path / "run" / "dagger", "no version", d.path / "root"), il::Error);
}

TEST(DatasetMinari, DiscreteActionsAreInt64) {
  TempDir d;
  il::ActionSpace a;
  a.discrete = true;
  a.n = 5;
  il::ObservationSpace s;
  s.parts.push_back({"state", il::Box{{1}, il::DType::Float32, {0}, {1}}});
  {
    il::DatasetWriter w(d.path / "ds", s, a, meta());
    il::ObservationBatch b(s, 1);
    int h = w.begin_episode(3);
    for (float act : {4.0f, 1.0f}) w.add_step(h, b.at(0), std::span<const float>(&act, 1), 0, false, false);
    w.end_episode(h, b.at(0));
    w.commit();
  }
  EXPECT_EQ(metadata(d.path / "ds")["action_space"],
            "{\"type\": \"Discrete\", \"dtype\": \"int64\", \"start\": 0, \"n\": 5}");
  hid_t f = H5Fopen((d.path / "ds/data/main_data.hdf5").c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  EXPECT_EQ(dtype_of(f, "episode_0/actions"), "int64");
  H5Fclose(f);
  auto ds = il::Dataset::load(d.path / "ds");
  EXPECT_TRUE(ds.action_space().discrete);
  EXPECT_EQ(ds.transitions().actions()[0], 4.0f);
}

TEST(DatasetMinari, UncommittedWriterLeavesNothing) {
  TempDir d;
  {
    il::DatasetWriter w(d.path / "ds", space(), actions(), meta());
    w.begin_episode(0);
  }
  EXPECT_TRUE(fs::is_empty(d.path));
}

TEST(DatasetMinari, DatasetIdsAreChecked) {
  for (const char* ok : {"car_racing/pilot-v0", "pilot-v12", "a/b/c-d_e-v3"}) EXPECT_NO_THROW(il::check_dataset_id(ok));
  // Minari's DATASET_ID_RE wants at least two characters in a namespace: "a/b-v0" is refused there too.
  for (const char* bad : {"pilot", "pilot-v", "../x-v0", "/abs-v0", "a//b-v0", "spa ce-v0", "", "a/b-v0"})
    EXPECT_THROW(il::check_dataset_id(bad), il::Error) << bad;
  EXPECT_EQ(il::default_dataset_id("", "car_racing", "demos"), "car_racing/demos-v0");
  EXPECT_EQ(il::default_dataset_id("x/y-v1", "car_racing", "demos"), "x/y-v1");
  il::DatasetMeta m = meta();
  m.dataset_id = "bad id";
  TempDir d;
  EXPECT_THROW(il::DatasetWriter(d.path / "ds", space(), actions(), m), il::Error);
}

TEST(DatasetMinari, DamagedOrUnsupportedMetadataIsAnErrorNamingFileAndKey) {
  TempDir d;
  write_sample(d.path / "ds", meta());
  const json good = metadata(d.path / "ds");
  struct Case {
    const char* key;
    json value;
    const char* expect;
  };
  const std::vector<Case> cases = {
      {"total_steps", 9, "total_steps says 9 but the episodes hold 8"},
      {"total_steps", -1, "'total_steps' is -1"},
      {"total_episodes", 3, "missing group 'episode_2'"},
      {"data_format", "arrow", "data_format 'arrow' is not supported"},
      {"observation_space", "{\"type\": \"Discrete\", \"n\": 3, \"start\": 0}", "only Box and Dict-of-Box"},
      {"observation_space",
       "{\"type\": \"Dict\", \"subspaces\": {\"state\": {\"type\": \"Box\", \"dtype\": "
       "\"float32\", \"shape\": [3], \"low\": [0, 0, 0], \"high\": [1, 1, 1]}}}",
       "dataset 'state' has shape (4, 2), expected (4, 3)"},
      {"observation_space",
       "{\"type\": \"Box\", \"dtype\": \"int16\", \"shape\": [2], \"low\": [0, 0], \"high\": [1, 1]}",
       "dtype \"int16\" is not supported"},
      {"observation_space", "not json", "observation_space: not valid JSON"},
      {"action_space",
       "{\"type\": \"Box\", \"dtype\": \"float32\", \"shape\": [3], \"low\": [0, 0], \"high\": [1, 1, 1]}",
       "low holds 2 values for 3 elements"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.expect);
    json m = good;
    m[c.key] = c.value;
    rewrite_metadata(d.path / "ds", m);
    const std::string e = load_error(d.path / "ds");
    EXPECT_NE(e.find(c.expect), std::string::npos) << e;
    EXPECT_NE(e.find(d.path.string()), std::string::npos) << e;
  }
  json m = good;
  m.erase("observation_space");
  rewrite_metadata(d.path / "ds", m);
  EXPECT_NE(load_error(d.path / "ds").find("metadata.json: missing key 'observation_space'"), std::string::npos);
  write_text(d.path / "ds" / "data" / "metadata.json", "{\"total");
  EXPECT_NE(load_error(d.path / "ds").find("metadata.json: not a JSON object"), std::string::npos);
}

TEST(DatasetMinari, TruncatedDataFileIsAnErrorNamingIt) {
  TempDir d;
  write_sample(d.path / "ds", meta());
  const fs::path h5 = d.path / "ds" / "data" / "main_data.hdf5";
  fs::resize_file(h5, fs::file_size(h5) / 2);
  const std::string e = load_error(d.path / "ds");
  EXPECT_NE(e.find("main_data.hdf5"), std::string::npos) << e;
}

TEST(DatasetMinari, JpegEncodedImagesAreRefusedWithTheReason) {
  // What Minari writes for a 32x32 uint8 image part when jpeg_encoding is on: a variable-length
  // byte string per frame. Simulated by declaring the stored pixels as an image of another shape.
  TempDir d;
  il::ObservationSpace s;
  s.parts.push_back({"pixels", il::Box{{32, 32, 3}, il::DType::UInt8, {0}, {255}}});
  {
    il::DatasetWriter w(d.path / "ds", s, actions(), meta());
    il::ObservationBatch b(s, 1);
    float act[3] = {0, 0, 0};
    int h = w.begin_episode(0);
    w.add_step(h, b.at(0), act, 0, true, false);
    w.end_episode(h, b.at(0));
    w.commit();
  }
  EXPECT_NO_THROW(il::Dataset::load_in_process(d.path / "ds"));
  json m = metadata(d.path / "ds");
  std::string obs = m["observation_space"];
  m["observation_space"] = obs.replace(obs.find("[32, 32, 3]"), 11, "[32, 96, 1]");
  m.erase("jpeg_encoding");
  rewrite_metadata(d.path / "ds", m);
  const std::string e = load_error(d.path / "ds");
  EXPECT_NE(e.find("JPEG-encoded"), std::string::npos) << e;
}

TEST(DatasetMinari, FolderThatIsNotADatasetIsAnErrorNamingIt) {
  TempDir d;
  fs::create_directories(d.path / "empty");
  const std::string e = load_error(d.path / "empty");
  EXPECT_NE(e.find("empty: cannot read: it is a directory, but not a Minari dataset"), std::string::npos) << e;
}

// Frames in many chunks (16 a chunk, the last one part-full) are inflated in parallel from the raw
// chunks: they read back byte for byte, in the child and in process, and a damaged chunk is an
// error naming the file, not frames made of whatever inflated.
TEST(DatasetMinari, FramesInManyChunksReadBackExactlyAndADamagedChunkIsAnError) {
  TempDir d;
  const int steps = 40;  // 41 frames: chunks of 16, 16 and 9
  auto byte = [](int t, int k) { return static_cast<uint8_t>((t * 7 + k * 13 + (t * k) % 5) % 251); };
  {
    il::ObservationBatch obs(il::test::sample_space(), 1);
    il::Observation o = obs.at(0);
    il::DatasetWriter w(d.path / "ds", il::test::sample_space(), il::test::sample_actions(), meta());
    const int e = w.begin_episode(3);
    for (int t = 0; t <= steps; ++t) {
      for (int k = 0; k < 60; ++k) o.bytes(0)[k] = byte(t, k);
      const float a[3] = {0, 0, 0};
      if (t < steps)
        w.add_step(e, o, a, 1.0, false, t == steps - 1);
      else
        w.end_episode(e, o);
    }
    w.commit();
  }
  for (const auto& ds : {il::Dataset::load(d.path / "ds"), il::Dataset::load_in_process(d.path / "ds")}) {
    ASSERT_EQ(ds.transitions().size(), steps);
    const uint8_t* px = ds.transitions().part("pixels");
    int wrong = 0;
    for (int t = 0; t < steps; ++t)
      for (int k = 0; k < 60; ++k) wrong += px[t * 60 + k] != byte(t, k);
    EXPECT_EQ(wrong, 0);
  }
  // Where the second chunk lies in the file, then garbage in its middle.
  const fs::path file = d.path / "ds/data/main_data.hdf5";
  haddr_t addr = 0;
  hsize_t size = 0;
  {
    hid_t f = H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    ASSERT_GE(f, 0);
    hid_t ds = H5Dopen2(f, "episode_0/observations/pixels", H5P_DEFAULT);
    ASSERT_GE(ds, 0);
    hsize_t nchunks = 0;
    hid_t space = H5Dget_space(ds);
    H5Dget_num_chunks(ds, space, &nchunks);
    EXPECT_EQ(nchunks, 3u);
    hsize_t offset[4];
    unsigned mask = 0;
    EXPECT_GE(H5Dget_chunk_info(ds, space, 1, offset, &mask, &addr, &size), 0);
    H5Sclose(space), H5Dclose(ds), H5Fclose(f);
  }
  ASSERT_GT(size, 16u);
  {
    std::fstream io(file, std::ios::in | std::ios::out | std::ios::binary);
    io.seekp(static_cast<std::streamoff>(addr + size / 2));
    const char junk[8] = {'\xff', '\x00', '\x13', '\x37', '\xff', '\xee', '\x01', '\x99'};
    io.write(junk, sizeof junk);
  }
  try {
    il::Dataset::load(d.path / "ds");
    ADD_FAILURE() << "a damaged chunk loaded";
  } catch (const il::Error& e) {
    EXPECT_NE(std::string(e.what()).find("main_data.hdf5"), std::string::npos) << e.what();
  }
}
