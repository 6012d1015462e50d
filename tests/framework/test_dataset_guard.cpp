// Reading files in a child process (framework/sdk/src/isolate.h) and Dataset::load's use of it: a
// crafted HDF5 file that crashes libhdf5 is an error naming the file, not a dead runner.
#include <gtest/gtest.h>

#include <csignal>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iterator>

#include "il/dataset.h"
#include "il/error.h"
#include "il_test/support.h"
#include "isolate.h"

namespace fs = std::filesystem;
using namespace il::test;

namespace {

std::string isolated_error(unsigned cpu_seconds, const std::function<void()>& fn) {
  try {
    il::detail::run_isolated("subject.h5", "reading it", cpu_seconds, fn);
  } catch (const il::Error& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(Isolated, ReturnsWhenTheCallReturns) {
  EXPECT_EQ(isolated_error(5, [] {}), "");
}

TEST(Isolated, PassesTheChildsErrorMessageOn) {
  EXPECT_EQ(isolated_error(5, [] { throw il::Error("subject.h5: missing attribute 'x'"); }),
            "subject.h5: missing attribute 'x'");
}

TEST(Isolated, ACrashIsAnErrorNamingTheSubjectAndTheSignal) {
  // SIGABRT rather than SIGSEGV: AddressSanitizer turns a SIGSEGV into its report and exit(1).
  const std::string e = isolated_error(5, [] { std::abort(); });
  EXPECT_NE(e.find("subject.h5: reading it crashed (SIGABRT)"), std::string::npos) << e;
}

TEST(Isolated, ALoopEndsAtTheCpuBudget) {
  const std::string e = isolated_error(1, [] {
    for (;;) asm volatile("");  // spins (an empty loop without side effects would be undefined)
  });
  EXPECT_NE(e.find("subject.h5: reading it took more than 1 s of CPU time"), std::string::npos) << e;
}

TEST(Isolated, AnExitWithoutAMessageIsAnError) {
  const std::string e = isolated_error(5, [] { std::_Exit(3); });
  EXPECT_NE(e.find("subject.h5: reading it failed (the process exited with status 3)"), std::string::npos) << e;
}

TEST(Isolated, NothingTheChildChangesReachesTheParent) {
  int value = 1;
  EXPECT_EQ(isolated_error(5, [&] { value = 2; }), "");
  EXPECT_EQ(value, 1);
}

// Finding F3 of the fuzzing (docs/reliability.md): a global-heap object whose size runs past its
// collection makes libhdf5 1.10.8 copy that many bytes (SIGSEGV, or an ASan report). The dataset is
// the fuzz corpus' seed with the size of heap object 1 (the `format` string) set to 1 GiB.
TEST(DatasetGuard, AHeapObjectLongerThanItsCollectionIsAnErrorNamingTheFile) {
  TempDir d;
  std::ifstream in(source_dir() / "tests/fuzz/corpus/fuzz_dataset/point_mass_1ep.h5", std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto gcol = bytes.find("GCOL");
  ASSERT_NE(gcol, std::string::npos) << "the seed has no global heap";
  const std::size_t object_size = gcol + 16 + 8;  // collection header 16 bytes; object: idx, refs, reserved, size
  ASSERT_EQ(bytes.substr(gcol + 16 + 16, 12), "il-dataset-1") << "heap object 1 is not the format string";
  const uint64_t huge = uint64_t{1} << 30;
  std::memcpy(bytes.data() + object_size, &huge, sizeof huge);
  const fs::path file = d.path / "crafted.h5";
  std::ofstream(file, std::ios::binary) << bytes;
  std::string error;
  try {
    il::Dataset::load(file);
  } catch (const il::Error& e) {
    error = e.what();
  }
  EXPECT_EQ(error.rfind(file.string() + ": ", 0), 0u) << error;
}

// The child hands the loaded dataset back in a binary form: everything must arrive as loaded.
TEST(DatasetGuard, TheDatasetHandedBackEqualsAnInProcessLoad) {
  for (const char* name : {"point_mass_2ep.h5", "car_racing_pixels_1step.h5"}) {
    SCOPED_TRACE(name);
    const fs::path file = source_dir() / "tests/fuzz/corpus/fuzz_dataset" / name;
    const auto a = il::Dataset::load(file), b = il::Dataset::load_in_process(file);
    ASSERT_GT(b.transitions().size(), 0);
    EXPECT_EQ(a.observation_space().str(), b.observation_space().str());
    EXPECT_EQ(a.action_space().str(), b.action_space().str());
    EXPECT_EQ(a.meta().env, b.meta().env);
    EXPECT_EQ(a.meta().source, b.meta().source);
    EXPECT_EQ(a.meta().seeds, b.meta().seeds);
    EXPECT_EQ(a.meta().layout, b.meta().layout);
    EXPECT_EQ(a.meta().dataset_id, b.meta().dataset_id);
    EXPECT_EQ(a.meta().algorithm, b.meta().algorithm);
    ASSERT_EQ(a.episodes().size(), b.episodes().size());
    for (std::size_t e = 0; e < a.episodes().size(); ++e) {
      EXPECT_EQ(a.episodes()[e].seed, b.episodes()[e].seed);
      EXPECT_EQ(a.episodes()[e].length, b.episodes()[e].length);
      EXPECT_EQ(a.episodes()[e].ret, b.episodes()[e].ret);
      EXPECT_EQ(a.episodes()[e].terminated, b.episodes()[e].terminated);
      EXPECT_EQ(a.episodes()[e].truncated, b.episodes()[e].truncated);
    }
    EXPECT_EQ(a.episode_rows(), b.episode_rows());
    const auto &ta = a.transitions(), &tb = b.transitions();
    ASSERT_EQ(ta.size(), tb.size());
    ASSERT_EQ(ta.parts(), tb.parts());
    ASSERT_EQ(ta.action_dim(), tb.action_dim());
    EXPECT_EQ(ta.space().str(), tb.space().str());
    for (const auto& p : ta.parts())
      EXPECT_EQ(std::memcmp(ta.part(p), tb.part(p), ta.part_bytes(p) * static_cast<std::size_t>(ta.size())), 0) << p;
    EXPECT_EQ(
        std::memcmp(ta.actions(), tb.actions(), sizeof(float) * static_cast<std::size_t>(ta.size() * ta.action_dim())),
        0);
  }
}
