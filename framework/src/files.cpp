#include "il/files.h"

#include <fcntl.h>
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

std::string read_file(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(path.string() + ": cannot read: " + std::strerror(errno));
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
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
