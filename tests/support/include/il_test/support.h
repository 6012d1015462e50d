// The one test support library every suite links: temporary directories, files, running the
// runner (or any command) and capturing its output, and the build tree's plugin registry.
#pragma once
#include <filesystem>
#include <string>

#include "il/registry.h"

namespace il::test {

namespace fs = std::filesystem;

// A fresh empty directory under the system temp dir, removed at scope exit.
class TempDir {
 public:
  explicit TempDir(const std::string& prefix = "il_test");
  ~TempDir();
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const fs::path& operator*() const { return path; }
  fs::path operator/(const fs::path& p) const { return path / p; }
  fs::path path;
};

void write_text(const fs::path& p, const std::string& text);  // creates parent directories
std::string read_text(const fs::path& p);                     // throws when unreadable

struct CommandResult {
  int status = -1;     // exit status; -1 when killed by a signal or not started
  std::string output;  // stdout and stderr, interleaved
};
// Runs `cmd` with /bin/sh and captures both streams.
CommandResult run_command(const std::string& cmd);
// `runner ARGS` from the build tree (it finds the build's plugins beside itself).
CommandResult run_runner(const std::string& args);
// Single-quoted for /bin/sh.
std::string shell_quote(const std::string& s);

std::string runner();   // path of the build tree's runner binary
fs::path plugin_dir();  // the build tree's plugin folder
fs::path source_dir();  // the repository root (configs/, experiments/)
fs::path data_dir();    // tests/data: recordings and other test data (never optional)

// The build tree's plugins, loaded once per test process.
PluginRegistry& registry();

}  // namespace il::test
