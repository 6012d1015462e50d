// HDF5 datasets in the single-file layout of earlier versions (still written with `minari: false`
// and read from old runs): round trip, several episodes recorded at once, and clear errors for
// truncated, foreign and non-HDF5 files. The Minari layout: test_dataset_minari.cpp.
#include <gtest/gtest.h>

#include <hdf5.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <thread>

#include "dataset_sample.h"
#include "il/dataset.h"
#include "il_test/support.h"

namespace fs = std::filesystem;
using namespace il::test;

namespace {

il::ObservationSpace space() { return sample_space(); }
il::ActionSpace actions() { return sample_actions(); }

// Writes two interleaved episodes (lengths 3 and 5) with recognisable values, single-file layout.
void write_sample(const fs::path& path) {
  il::DatasetMeta meta;
  meta.env = "plugin: point_mass\n";
  meta.source = "plugin: expert\n";
  meta.layout = il::DatasetLayout::SingleFile;
  il::test::write_sample_dataset(path, meta);
}

std::string load_error(const fs::path& p) {
  try {
    il::Dataset::load(p);
  } catch (const il::Error& e) {
    return e.what();
  }
  ADD_FAILURE() << "loaded " << p;
  return "";
}

}  // namespace

TEST(Dataset, RoundTripKeepsEpisodesMetadataBoundsAndTransitions) {
  TempDir d;
  write_sample(d.path / "demo.h5");
  auto ds = il::Dataset::load(d.path / "demo.h5");
  ASSERT_EQ(ds.episodes().size(), 2u);
  EXPECT_EQ(ds.episodes()[0].seed, 11);
  EXPECT_EQ(ds.episodes()[0].length, 3);
  EXPECT_TRUE(ds.episodes()[0].terminated);
  EXPECT_DOUBLE_EQ(ds.episodes()[0].ret, 3.0);
  EXPECT_EQ(ds.episodes()[1].length, 5);
  EXPECT_TRUE(ds.episodes()[1].truncated);
  EXPECT_EQ(ds.meta().env, "plugin: point_mass\n");
  EXPECT_EQ(ds.observation_space().at("state").box.low_at(0), -INFINITY);
  EXPECT_EQ(ds.observation_space().at("state").box.high_at(1), INFINITY);
  EXPECT_EQ(ds.meta().seeds, (std::vector<int64_t>{11, 12}));
  const auto& t = ds.transitions();
  ASSERT_EQ(t.size(), 8);
  EXPECT_EQ(t.part("pixels")[0], 0);
  EXPECT_EQ(t.part("pixels")[60 * 4 + 7], static_cast<uint8_t>(50 + 1 + 7));  // episode 1, t = 1
  const float* s = reinterpret_cast<const float*>(t.part("state"));
  EXPECT_EQ(s[2 * 5 + 1], 2.0f);
  EXPECT_FLOAT_EQ(t.actions()[3 * 2], 0.2f);
  EXPECT_FLOAT_EQ(t.actions()[3 * (3 + 4) + 1], 1.0f);
  EXPECT_EQ(ds.episode_rows()[1], (std::pair<int64_t, int64_t>{3, 8}));
}

TEST(Dataset, LoadingSomePartsLoadsOnlyThose) {
  TempDir d;
  write_sample(d.path / "demo.h5");
  auto st = il::Dataset::load(d.path / "demo.h5", {"state"});
  EXPECT_EQ(st.transitions().parts(), std::vector<std::string>{"state"});
}

TEST(Dataset, LoadingAnUnknownPartIsAnError) {
  TempDir d;
  write_sample(d.path / "demo.h5");
  EXPECT_THROW(il::Dataset::load(d.path / "demo.h5", {"depth"}), il::Error);
}

TEST(Dataset, GatherCopiesTheRowsAndTheirLabelsInOrder) {
  TempDir d;
  write_sample(d.path / "demo.h5");
  auto ds = il::Dataset::load(d.path / "demo.h5");
  il::ObservationBatch batch;
  std::vector<float> labels;
  ds.transitions().gather({7, 0}, batch, &labels);
  EXPECT_EQ(batch.size(), 2);
  EXPECT_EQ(batch.part<float>("state")[1], 4.0f);
  EXPECT_FLOAT_EQ(labels[3 + 0], 0.0f);
}

TEST(Dataset, UncommittedWriterLeavesNothing) {
  TempDir d;
  {
    il::DatasetMeta meta;
    meta.layout = il::DatasetLayout::SingleFile;
    il::DatasetWriter w(d.path / "x.h5", space(), actions(), meta);
    w.begin_episode(0);
  }
  EXPECT_FALSE(fs::exists(d.path / "x.h5"));
  EXPECT_TRUE(fs::is_empty(d.path));
}

TEST(Dataset, TruncatedFileIsAnErrorNamingIt) {
  TempDir d;
  write_sample(d.path / "demo.h5");
  auto size = fs::file_size(d.path / "demo.h5");
  fs::copy_file(d.path / "demo.h5", d.path / "cut.h5");
  fs::resize_file(d.path / "cut.h5", size / 2);
  std::string e = load_error(d.path / "cut.h5");
  EXPECT_NE(e.find("cut.h5"), std::string::npos) << e;
}

TEST(Dataset, NonHdf5FileIsAClearError) {
  TempDir d;
  write_text(d.path / "text.h5", "hello");
  std::string e = load_error(d.path / "text.h5");
  EXPECT_NE(e.find("not an HDF5 file"), std::string::npos) << e;
}

TEST(Dataset, ForeignHdf5FileIsAClearError) {
  TempDir d;
  hid_t f = H5Fcreate((d.path / "foreign.h5").c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  H5Fclose(f);
  std::string e = load_error(d.path / "foreign.h5");
  EXPECT_NE(e.find("not a dataset of this framework"), std::string::npos) << e;
}

TEST(Dataset, OldFilesOfEarlierRunsStillLoad) {
  // Written by the single-file writer before the Minari layout (the fuzz corpus keeps them).
  auto ds = il::Dataset::load(source_dir() / "tests/fuzz/corpus/fuzz_dataset/point_mass_2ep.h5");
  EXPECT_EQ(ds.episodes().size(), 2u);
  EXPECT_EQ(ds.meta().layout, il::DatasetLayout::SingleFile);
  EXPECT_GT(ds.transitions().size(), 0);
}

TEST(Dataset, MissingFileIsAClearError) {
  TempDir d;
  std::string e = load_error(d.path / "missing.h5");
  EXPECT_NE(e.find("does not exist"), std::string::npos) << e;
}

// A dataset loaded again in the same process (bc, shift and dagger all read the demos) is the
// same dataset; a file replaced since (new contents, a new inode) is read again, and another
// choice of parts gives those parts.
TEST(Dataset, LoadingAgainGivesTheSameDatasetAndAReplacedFileIsReadAgain) {
  TempDir d;
  write_sample(d.path / "demo.h5");
  std::this_thread::sleep_for(std::chrono::milliseconds(200));  // older than a clock tick: may be kept
  const auto a = il::Dataset::load(d.path / "demo.h5");
  const auto b = il::Dataset::load(d.path / "demo.h5");
  ASSERT_EQ(a.episodes().size(), b.episodes().size());
  for (std::size_t i = 0; i < a.episodes().size(); ++i) EXPECT_EQ(a.episodes()[i].ret, b.episodes()[i].ret);
  ASSERT_EQ(a.transitions().size(), b.transitions().size());
  for (const auto& part : a.transitions().parts())
    EXPECT_EQ(std::memcmp(a.transitions().part(part), b.transitions().part(part),
                          a.transitions().part_bytes(part) * a.transitions().size()),
              0)
        << part;
  EXPECT_EQ(b.episodes()[1].ret, 2.5);  // 5 steps of 0.5

  il::DatasetMeta meta;
  meta.layout = il::DatasetLayout::SingleFile;
  il::test::write_sample_dataset(d.path / "next.h5", meta, false, /*growing_reward=*/true);
  fs::rename(d.path / "next.h5", d.path / "demo.h5");
  const auto c = il::Dataset::load(d.path / "demo.h5");
  EXPECT_EQ(c.episodes()[1].ret, 0.5 * (0 + 1 + 2 + 3 + 4));

  const auto s = il::Dataset::load(d.path / "demo.h5", {"state"});
  EXPECT_EQ(s.transitions().parts(), (std::vector<std::string>{"state"}));
}
