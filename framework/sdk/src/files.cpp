#include "il/files.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdio>  // renameat2
#include <cstring>
#include <fstream>
#include <sstream>

#include "il/error.h"

namespace il {

static fs::path temp_name(const fs::path& target) {
  static std::atomic<unsigned> counter{0};
  return target.parent_path() /
         ("." + target.filename().string() + ".tmp." + std::to_string(::getpid()) + "." + std::to_string(counter++));
}

static void fsync_path(const fs::path& p) {
  int fd = ::open(p.c_str(), O_RDONLY);
  if (fd >= 0) {
    ::fsync(fd);
    ::close(fd);
  }
}

void write_file_atomic(const fs::path& path, std::string_view content) {
  AtomicFile f(path);
  {
    std::ofstream out(f.temp_path(), std::ios::binary);
    if (!out) throw Error(path.string() + ": cannot write: " + std::strerror(errno));
    out.write(content.data(), static_cast<std::streamsize>(content.size()));
    out.flush();
    if (!out) throw Error(path.string() + ": write failed: " + std::strerror(errno));
  }
  f.commit();
}

// What a stat mode is when it is not a regular file ("" for a regular file).
static std::string kind_of(mode_t mode) {
  if (S_ISREG(mode)) return "";
  if (S_ISFIFO(mode)) return "a FIFO";
  if (S_ISCHR(mode)) return "a character device";
  if (S_ISBLK(mode)) return "a block device";
  if (S_ISDIR(mode)) return "a directory";
  if (S_ISSOCK(mode)) return "a socket";
  return "not a regular file";
}

[[noreturn]] static void refuse(const fs::path& path, const std::string& kind) {
  throw Error(path.string() + ": cannot read: it is " + kind + ", not a regular file");
}

static void check_stat(const fs::path& path, const struct stat& st, std::uintmax_t max_size) {
  const std::string kind = kind_of(st.st_mode);
  if (!kind.empty()) refuse(path, kind);
  if (max_size > 0 && static_cast<std::uintmax_t>(st.st_size) > max_size)
    throw Error(path.string() + ": cannot read: " + std::to_string(st.st_size) + " bytes, more than the limit of " +
                std::to_string(max_size) + " bytes for this file");
}

[[noreturn]] static void unreadable(const fs::path& path, int err) {
  if (err == ELOOP) refuse(path, "a symlink loop");
  throw Error(path.string() + ": cannot read: " + std::strerror(err));
}

std::string special_file_kind(const fs::path& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) return errno == ELOOP ? "a symlink loop" : "";
  const std::string kind = kind_of(st.st_mode);
  return kind == "not a regular file" ? "a special file" : kind;
}

bool entry_exists(const fs::path& path) noexcept {
  struct stat st {};
  return ::lstat(path.c_str(), &st) == 0 || errno == ELOOP;
}

void check_input_file(const fs::path& path, std::uintmax_t max_size) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) unreadable(path, errno);
  check_stat(path, st, max_size);
}

int open_input_file(const fs::path& path, std::uintmax_t max_size) {
  // stat first: opening some devices has effects of its own; fstat after: the path may have been
  // replaced in between, and the descriptor is what is read.
  check_input_file(path, max_size);
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC | O_NOCTTY);
  if (fd < 0) unreadable(path, errno);
  struct stat st {};
  try {
    if (::fstat(fd, &st) != 0) unreadable(path, errno);
    check_stat(path, st, max_size);
    const int flags = ::fcntl(fd, F_GETFL);
    if (flags < 0 || ::fcntl(fd, F_SETFL, flags & ~O_NONBLOCK) < 0) unreadable(path, errno);
  } catch (...) {
    ::close(fd);
    throw;
  }
  return fd;
}

std::string read_file(const fs::path& path, std::uintmax_t max_size) {
  const int fd = open_input_file(path, max_size);
  struct Closer {
    int fd;
    ~Closer() { ::close(fd); }
  } closer{fd};
  struct stat st {};
  std::string out;
  if (::fstat(fd, &st) == 0 && st.st_size > 0) out.reserve(static_cast<std::size_t>(st.st_size));
  char buf[65536];
  for (;;) {
    const ssize_t n = ::read(fd, buf, sizeof buf);
    if (n < 0) {
      if (errno == EINTR) continue;
      unreadable(path, errno);
    }
    if (n == 0) break;
    out.append(buf, static_cast<std::size_t>(n));
    if (max_size > 0 && out.size() > max_size)  // the file grew while it was read
      throw Error(path.string() + ": cannot read: more than the limit of " + std::to_string(max_size) +
                  " bytes for this file");
  }
  return out;
}

fs::path inside_dir(const fs::path& dir, const std::string& relative, const std::string& what) {
  auto fail = [&](const std::string& why) {
    throw Error(what + ": '" + printable(relative) + "' " + why + ": expected a relative path inside " + dir.string());
  };
  if (relative.empty()) fail("is empty");
  if (relative.find('\0') != std::string::npos) fail("contains a NUL character");
  const fs::path rel(relative);
  if (rel.is_absolute() || rel.has_root_directory() || rel.has_root_name()) fail("is an absolute path");
  for (const auto& part : rel)
    if (part == "..") fail("has a '..' component");
  const fs::path joined = dir / rel;
  // Symlinks on the way (the entry itself or a folder in it) may lead out: compare the resolved
  // path with the resolved directory.
  std::error_code ec;
  const fs::path real_dir = fs::weakly_canonical(fs::absolute(dir, ec), ec);
  if (ec) fail("cannot be checked (" + dir.string() + ": " + ec.message() + ")");
  const fs::path real = fs::weakly_canonical(fs::absolute(joined, ec), ec);
  if (ec) fail("cannot be resolved (" + ec.message() + ")");
  const fs::path below = real.lexically_relative(real_dir);
  if (below.empty() || *below.begin() == "..") fail("leads outside through a symlink");
  if (below == ".") fail("names the directory itself");
  return joined;
}

AtomicFile::AtomicFile(fs::path target) : target_(std::move(target)), temp_(temp_name(target_)) {
  if (!target_.parent_path().empty()) fs::create_directories(target_.parent_path());
}

AtomicFile::~AtomicFile() {
  if (!committed_) {
    std::error_code ec;
    fs::remove_all(temp_, ec);
  }
}

void AtomicFile::commit() {
  if (fs::is_regular_file(temp_)) fsync_path(temp_);
  std::error_code ec;
  if (fs::is_directory(temp_) && fs::is_directory(target_)) {
    // A directory cannot be renamed over a non-empty one: swap the two atomically, so a crash
    // leaves the old or the new one in place, never none, then delete the old one.
    if (::renameat2(AT_FDCWD, temp_.c_str(), AT_FDCWD, target_.c_str(), RENAME_EXCHANGE) == 0) {
      committed_ = true;
      fs::remove_all(temp_, ec);
      if (!target_.parent_path().empty()) fsync_path(target_.parent_path());
      return;
    }
    fs::remove_all(target_, ec);  // a file system without RENAME_EXCHANGE
  }
  fs::rename(temp_, target_, ec);
  if (ec) throw Error(target_.string() + ": cannot move the finished file into place: " + ec.message());
  committed_ = true;
  if (!target_.parent_path().empty()) fsync_path(target_.parent_path());
}

}  // namespace il
