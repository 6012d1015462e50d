// Running a call in a forked child process, for reading files with libraries that can crash or
// loop on crafted input (libhdf5): the child's death becomes an il::Error, never the caller's.
#pragma once
#include <functional>
#include <string>

namespace il::detail {

// Runs `fn` in a forked child limited to `cpu_seconds` of CPU (and four times that of wall time).
// Returns when fn returned. If fn threw, throws il::Error with its message. If the child died,
// throws il::Error "<subject>: <task> crashed (SIGSEGV) ..." / "... took more than N s of CPU
// time ..." / "... was interrupted". Nothing fn computes comes back.
void run_isolated(const std::string& subject, const std::string& task, unsigned cpu_seconds,
                  const std::function<void()>& fn);

// The same, where fn writes its result to the descriptor it is given (an in-memory file, memfd):
// returns that file's descriptor, for the caller to read (e.g. mmap) and close, once the child has
// exited cleanly. This spares the caller the repeated work.
int run_isolated_with_result(const std::string& subject, const std::string& task, unsigned cpu_seconds,
                             const std::function<void(int out_fd)>& fn);

}  // namespace il::detail
