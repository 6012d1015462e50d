// Fault injection for the kill/resume tests, loaded with LD_PRELOAD into a runner:
//   IL_KILL_AT=rename:N  SIGKILL just before the N-th rename(2)/renameat(2)/renameat2(2) (every
//                        atomic file and checkpoint commit)
//   IL_KILL_AT=write:N   the N-th write to a regular file writes half its bytes, then SIGKILL
//                        (a torn write inside metrics, checkpoints, datasets, state files)
//   IL_KILL_COUNT=FILE   at exit, appends "rename R\nwrite W\n" (the totals of a whole run)
//   IL_KILL_SIGNAL=INT   at the point, a Ctrl-C instead: SIGINT, and the call completes in full
// It intercepts libc's entry points, so the runner needs no test hooks of its own.
#define _GNU_SOURCE
#include <dlfcn.h>
#include <signal.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/uio.h>
#include <unistd.h>

static atomic_long renames, writes;
static long kill_rename = -1, kill_write = -1;
static int interrupt_only;  // IL_KILL_SIGNAL=INT

__attribute__((constructor)) static void init(void) {
  const char* at = getenv("IL_KILL_AT");
  if (!at) return;
  if (strncmp(at, "rename:", 7) == 0) kill_rename = atol(at + 7);
  if (strncmp(at, "write:", 6) == 0) kill_write = atol(at + 6);
  const char* sig = getenv("IL_KILL_SIGNAL");
  interrupt_only = sig && strcmp(sig, "INT") == 0;
}

__attribute__((destructor)) static void report(void) {
  const char* file = getenv("IL_KILL_COUNT");
  if (!file) return;
  FILE* f = fopen(file, "a");
  if (!f) return;
  fprintf(f, "rename %ld\nwrite %ld\n", atomic_load(&renames), atomic_load(&writes));
  fclose(f);
}

static void die(void) {
  raise(SIGKILL);
  _exit(137);  // not reached
}

static ssize_t interrupted(ssize_t r) {
  raise(SIGINT);
  return r;
}

static void before_rename(void) {
  if (atomic_fetch_add(&renames, 1) + 1 != kill_rename) return;
  if (interrupt_only) {
    raise(SIGINT);
    return;
  }
  die();
}

int rename(const char* from, const char* to) {
  static int (*real)(const char*, const char*);
  if (!real) real = (int (*)(const char*, const char*))dlsym(RTLD_NEXT, "rename");
  before_rename();
  return real(from, to);
}

int renameat(int fd1, const char* from, int fd2, const char* to) {
  static int (*real)(int, const char*, int, const char*);
  if (!real) real = (int (*)(int, const char*, int, const char*))dlsym(RTLD_NEXT, "renameat");
  before_rename();
  return real(fd1, from, fd2, to);
}

int renameat2(int fd1, const char* from, int fd2, const char* to, unsigned flags) {
  static int (*real)(int, const char*, int, const char*, unsigned);
  if (!real) real = (int (*)(int, const char*, int, const char*, unsigned))dlsym(RTLD_NEXT, "renameat2");
  before_rename();
  return real(fd1, from, fd2, to, flags);
}

static int is_regular(int fd) {
  struct stat st;
  return fstat(fd, &st) == 0 && S_ISREG(st.st_mode);
}

// Returns the byte count to write: all, or half when this write is the kill point.
static size_t before_write(int fd, size_t n, int* kill_after) {
  *kill_after = 0;
  if (!is_regular(fd)) return n;
  if (atomic_fetch_add(&writes, 1) + 1 != kill_write) return n;
  if (interrupt_only) {  // the write completes, then the Ctrl-C arrives
    *kill_after = 2;
    return n;
  }
  *kill_after = 1;
  return n / 2;
}

ssize_t write(int fd, const void* buf, size_t n) {
  static ssize_t (*real)(int, const void*, size_t);
  if (!real) real = (ssize_t(*)(int, const void*, size_t))dlsym(RTLD_NEXT, "write");
  int kill_after;
  size_t m = before_write(fd, n, &kill_after);
  if (kill_after == 2) return interrupted(real(fd, buf, n));
  if (kill_after) {
    if (m > 0) real(fd, buf, m);
    die();
  }
  return real(fd, buf, n);
}

ssize_t pwrite(int fd, const void* buf, size_t n, off_t off) {
  static ssize_t (*real)(int, const void*, size_t, off_t);
  if (!real) real = (ssize_t(*)(int, const void*, size_t, off_t))dlsym(RTLD_NEXT, "pwrite");
  int kill_after;
  size_t m = before_write(fd, n, &kill_after);
  if (kill_after == 2) return interrupted(real(fd, buf, n, off));
  if (kill_after) {
    if (m > 0) real(fd, buf, m, off);
    die();
  }
  return real(fd, buf, n, off);
}

ssize_t writev(int fd, const struct iovec* iov, int n) {
  static ssize_t (*real)(int, const struct iovec*, int);
  static ssize_t (*real_write)(int, const void*, size_t);
  if (!real) real = (ssize_t(*)(int, const struct iovec*, int))dlsym(RTLD_NEXT, "writev");
  if (!real_write) real_write = (ssize_t(*)(int, const void*, size_t))dlsym(RTLD_NEXT, "write");
  size_t total = 0;
  for (int i = 0; i < n; ++i) total += iov[i].iov_len;
  int kill_after;
  size_t m = before_write(fd, total, &kill_after);
  if (kill_after == 2) return interrupted(real(fd, iov, n));
  if (kill_after) {
    for (int i = 0; i < n && m > 0; ++i) {
      size_t k = iov[i].iov_len < m ? iov[i].iov_len : m;
      real_write(fd, iov[i].iov_base, k);
      m -= k;
    }
    die();
  }
  return real(fd, iov, n);
}

ssize_t pwrite64(int fd, const void* buf, size_t n, off_t off) { return pwrite(fd, buf, n, off); }
