// Atomic files: a replaced file leaves no temporaries, an uncommitted one never appears.
#include <gtest/gtest.h>

#include "il/files.h"
#include "il_test/support.h"

namespace fs = std::filesystem;
using namespace il::test;

TEST(Files, AtomicWriteReplacesTheFileAndLeavesNoTemporaries) {
  TempDir d;
  il::write_file_atomic(d.path / "a.json", "1");
  il::write_file_atomic(d.path / "a.json", "22");
  EXPECT_EQ(il::read_file(d.path / "a.json"), "22");
  int n = 0;
  for (auto& e : fs::directory_iterator(d.path)) (void)e, ++n;
  EXPECT_EQ(n, 1);
}

TEST(Files, UncommittedAtomicFileDoesNotAppear) {
  TempDir d;
  {
    il::AtomicFile f(d.path / "b.bin");
    write_text(f.temp_path(), "partial");
  }  // not committed: nothing appears
  EXPECT_FALSE(fs::exists(d.path / "b.bin"));
}
