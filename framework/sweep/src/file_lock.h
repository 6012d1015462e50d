// An flock on a file (internal to il_sweep): the manifest's lock, and the one that keeps two local
// `runner sweep` processes off one sweep directory.
#pragma once
#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <filesystem>

#include "il/error.h"

namespace il::sweep_detail {

struct FileLock {
  int fd = -1;
  FileLock(const std::filesystem::path& p, bool exclusive_nonblocking = false) {
    fd = ::open(p.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd < 0) throw Error(p.string() + ": cannot open the lock file");
    if (exclusive_nonblocking) {
      if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
        ::close(fd);
        fd = -1;
      }
    } else if (::flock(fd, LOCK_EX) != 0) {
      ::close(fd);
      throw Error(p.string() + ": cannot lock");
    }
  }
  ~FileLock() {
    if (fd >= 0) ::close(fd);
  }
  bool held() const { return fd >= 0; }
};

}  // namespace il::sweep_detail
