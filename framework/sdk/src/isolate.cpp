#include "isolate.h"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstring>

#include "il/error.h"

namespace il::detail {

namespace {

std::string signal_name(int sig) {
  const char* abbrev = sigabbrev_np(sig);
  return abbrev ? std::string("SIG") + abbrev : "signal " + std::to_string(sig);
}

[[noreturn]] void child(int fd, int out_fd, unsigned cpu_seconds, const std::function<void(int)>& fn) {
  // Ctrl-C must end the child too (the runner's handler only sets a flag).
  std::signal(SIGINT, SIG_DFL);
  std::signal(SIGTERM, SIG_DFL);
  rlimit cpu{cpu_seconds, cpu_seconds + 5};
  ::setrlimit(RLIMIT_CPU, &cpu);
  ::alarm(cpu_seconds * 4);  // wall clock: a call that blocks instead of spinning
  std::string msg;
  try {
    fn(out_fd);
    ::_exit(0);
  } catch (const std::exception& e) {
    msg = e.what();
  } catch (...) {
    msg = "unknown error";
  }
  if (msg.empty()) msg = "error without a message";
  for (std::size_t off = 0; off < msg.size();) {
    const ssize_t n = ::write(fd, msg.data() + off, msg.size() - off);
    if (n <= 0) break;
    off += static_cast<std::size_t>(n);
  }
  ::_exit(1);  // no destructors, no atexit handlers: they belong to the parent
}

}  // namespace

void run_isolated(const std::string& subject, const std::string& task, unsigned cpu_seconds,
                  const std::function<void()>& fn) {
  ::close(run_isolated_with_result(subject, task, cpu_seconds, [&](int) { fn(); }));
}

int run_isolated_with_result(const std::string& subject, const std::string& task, unsigned cpu_seconds,
                             const std::function<void(int out_fd)>& fn) {
  const int out = ::memfd_create("il-isolated-result", MFD_CLOEXEC);
  if (out < 0)
    throw Error(subject + ": cannot create an in-memory file for " + task +
                " in a child process: " + std::strerror(errno));
  struct Guard {
    int fd;
    ~Guard() {
      if (fd >= 0) ::close(fd);
    }
  } out_guard{out};
  int fds[2];
  if (::pipe2(fds, O_CLOEXEC) != 0)
    throw Error(subject + ": cannot create a pipe for " + task + " in a child process: " + std::strerror(errno));
  std::fflush(nullptr);  // unflushed output would be written twice
  const pid_t pid = ::fork();
  if (pid < 0) {
    const int err = errno;
    ::close(fds[0]);
    ::close(fds[1]);
    throw Error(subject + ": cannot fork for " + task + " in a child process: " + std::strerror(err));
  }
  if (pid == 0) {
    ::close(fds[0]);
    child(fds[1], out, cpu_seconds, fn);
  }
  ::close(fds[1]);
  std::string msg;
  char buf[4096];
  for (;;) {
    const ssize_t n = ::read(fds[0], buf, sizeof buf);
    if (n > 0 && msg.size() < (1u << 20)) msg.append(buf, static_cast<std::size_t>(n));
    if (n == 0 || (n < 0 && errno != EINTR)) break;
  }
  ::close(fds[0]);
  int st = 0;
  while (::waitpid(pid, &st, 0) < 0)
    if (errno != EINTR) throw Error(subject + ": lost the child process of " + task);
  if (WIFEXITED(st) && WEXITSTATUS(st) == 0) {
    out_guard.fd = -1;
    return out;
  }
  if (WIFEXITED(st) && !msg.empty()) throw Error(msg);
  const std::string limit = std::to_string(cpu_seconds) + " s of CPU time";
  if (WIFSIGNALED(st)) {
    const int sig = WTERMSIG(st);
    if (sig == SIGINT || sig == SIGTERM) throw Error(subject + ": " + task + " was interrupted");
    if (sig == SIGXCPU || sig == SIGALRM)
      throw Error(subject + ": " + task + " took more than " + limit + "; the file may be corrupt or crafted");
    if (sig == SIGKILL)
      throw Error(subject + ": " + task + " was killed (out of memory, or past " + limit +
                  "); the file may be corrupt or crafted");
    throw Error(subject + ": " + task + " crashed (" + signal_name(sig) + "); the file is corrupt or crafted");
  }
  // Exited non-zero without a message: a sanitizer or the library itself ended the process.
  throw Error(subject + ": " + task + " failed (the process exited with status " + std::to_string(WEXITSTATUS(st)) +
              "); the file is corrupt or crafted");
}

}  // namespace il::detail
