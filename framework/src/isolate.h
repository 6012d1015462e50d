// Running a call in a forked child process, for reading files with libraries that can crash or
// loop on crafted input (libhdf5): the child's death becomes an il::Error, never the caller's.
#pragma once
#include <functional>
#include <string>

namespace il::detail {

// Runs `fn` in a forked child limited to `cpu_seconds` of CPU (and four times that of wall time).
// Returns when fn returned. If fn threw, throws il::Error with its message. If the child died,
// throws il::Error "<subject>: <task> crashed (SIGSEGV) ..." / "... took more than N s of CPU
// time ..." / "... was interrupted". Nothing fn computes comes back: the caller repeats the work
// once the child has shown it is safe.
void run_isolated(const std::string& subject, const std::string& task, unsigned cpu_seconds,
                  const std::function<void()>& fn);

}  // namespace il::detail
