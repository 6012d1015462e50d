// File helpers: results are written atomically (temp file + rename) so a crash never leaves a
// half-written file behind.
#pragma once
#include <filesystem>
#include <string>
#include <string_view>

namespace il {

namespace fs = std::filesystem;

// Writes `content` to `path` via a temporary file in the same directory, fsync, rename.
void write_file_atomic(const fs::path& path, std::string_view content);
// Reads a whole file; throws il::Error naming the file if it cannot be read.
std::string read_file(const fs::path& path);

// A temporary file next to `target` that becomes `target` on commit() and is deleted otherwise.
// For writers that stream (datasets, checkpoints) rather than hand over a string.
class AtomicFile {
 public:
  explicit AtomicFile(fs::path target);
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;
  const fs::path& temp_path() const { return temp_; }
  const fs::path& target() const { return target_; }
  void commit();  // fsync + rename onto the target

 private:
  fs::path target_, temp_;
  bool committed_ = false;
};

}  // namespace il
