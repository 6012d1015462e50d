// File helpers: results are written atomically (temp file + rename) so a crash never leaves a
// half-written file behind.
#pragma once
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>

namespace il {

namespace fs = std::filesystem;

// Writes `content` to `path` via a temporary file in the same directory, fsync, rename.
void write_file_atomic(const fs::path& path, std::string_view content);

// Input files. Everything the framework reads back (specs, run files, checkpoints, datasets,
// plugin libraries) is refused unless it is a regular file (after following symlinks): a FIFO
// would block the open or the read forever, a device such as /dev/zero never ends, a directory or
// a symlink loop gives a library's cryptic error. The il::Error names the file and what it is:
// "<path>: cannot read: it is a FIFO, not a regular file". `max_size` (bytes, 0: no limit)
// refuses a larger file the same way.

// Size limits of files read back whole: a run file grown by accident or crafted to exhaust memory
// is refused by name. Run files (state.json, summary.json, stage.json, journals, run.json,
// checkpoints' JSON, sweep manifests) are kilobytes; metrics.jsonl grows with the run's records.
inline constexpr std::uintmax_t kMaxRunFileBytes = std::uintmax_t{256} << 20;
inline constexpr std::uintmax_t kMaxMetricsBytes = std::uintmax_t{1} << 30;

// Reads a whole file through open_input_file; throws il::Error naming the file. The limit holds
// for the bytes read too (a file that grows while it is read).
std::string read_file(const fs::path& path, std::uintmax_t max_size = kMaxRunFileBytes);
// Opens `path` with O_RDONLY | O_NONBLOCK | O_CLOEXEC (so that a FIFO never blocks), checks the
// descriptor with fstat as above and returns it (O_NONBLOCK cleared); the caller closes it.
int open_input_file(const fs::path& path, std::uintmax_t max_size = 0);
// The same check by stat(2) of the resolved path, for readers that open the file themselves
// (HDF5, torch::load, dlopen): call it right before handing the path over.
void check_input_file(const fs::path& path, std::uintmax_t max_size = 0);
// What `path` resolves to when it is not a regular file: "a FIFO", "a character device",
// "a block device", "a directory", "a socket", "a symlink loop"; "" for a regular file, and for a
// path that does not exist or cannot be examined.
std::string special_file_kind(const fs::path& path);
// Whether the name exists at all: a FIFO, a dangling symlink or a symlink loop counts (unlike
// fs::exists, which follows symlinks and throws on a loop). Readers with their own "missing"
// message test this, then check_input_file.
bool entry_exists(const fs::path& path) noexcept;

// `relative`, a path read back from a run file (state.json's stage outputs, ...), joined to `dir`
// if it stays inside: not empty, not absolute, no `..` component, not `dir` itself, and no symlink
// on the way that leads out of `dir`. Otherwise throws il::Error "<what>: '<relative>' ...:
// expected a relative path inside <dir>" (`what` names the file and the entry, e.g.
// "run/state.json: stage 'train' output 'policy'").
fs::path inside_dir(const fs::path& dir, const std::string& relative, const std::string& what);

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
