// Shared by the fuzz targets (tests/fuzz, docs/reliability.md "Fuzzing"): a scratch folder per
// process, input splitting, the plugin registry, and the rule for outcomes. A target returns
// normally when the code under test accepts the input or rejects it with il::Error (the error
// every reader here promises); anything else (a crash, a sanitizer report, another exception
// type, a broken invariant: il_fuzz_fail) ends the process so libFuzzer records the input.
#pragma once
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "il/registry.h"

namespace il_fuzz {

namespace fs = std::filesystem;

// A folder of this process under $TMPDIR (removed at exit), emptied for every input.
inline const fs::path& scratch() {
  static const fs::path dir = [] {
    const char* t = std::getenv("TMPDIR");
    std::string tmpl = std::string(t && *t ? t : "/tmp") + "/il-fuzz.XXXXXX";
    if (!mkdtemp(tmpl.data())) {
      std::perror("mkdtemp");
      std::abort();
    }
    static struct Cleanup {
      fs::path p;
      ~Cleanup() {
        std::error_code ec;
        fs::remove_all(p, ec);
      }
    } cleanup{tmpl};
    return fs::path(tmpl);
  }();
  return dir;
}

inline fs::path fresh_scratch() {
  const fs::path& d = scratch();
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(d, ec)) fs::remove_all(e.path(), ec);
  return d;
}

inline void write(const fs::path& path, std::string_view bytes) {
  fs::create_directories(path.parent_path());
  std::ofstream out(path, std::ios::binary);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

// Splits the input at lines that hold exactly "%%" (at most max_parts parts; the last one keeps
// any further separators).
inline std::vector<std::string> split_parts(std::string_view in, std::size_t max_parts) {
  std::vector<std::string> parts;
  std::size_t start = 0;
  while (parts.size() + 1 < max_parts) {
    std::size_t at = std::string_view::npos;
    for (std::size_t p = in.find("%%", start); p != std::string_view::npos; p = in.find("%%", p + 1)) {
      const bool line_start = p == 0 || in[p - 1] == '\n';
      const bool line_end = p + 2 == in.size() || in[p + 2] == '\n';
      if (line_start && line_end) {
        at = p;
        break;
      }
    }
    if (at == std::string_view::npos) break;
    parts.emplace_back(in.substr(start, at - start));
    start = std::min(in.size(), at + 3);
  }
  parts.emplace_back(in.substr(start));
  return parts;
}

// A broken invariant: printed, then abort() (a finding for libFuzzer and a failed replay).
[[noreturn]] inline void fail(const std::string& what) {
  std::fprintf(stderr, "FUZZ INVARIANT BROKEN: %s\n", what.c_str());
  std::abort();
}

// The in-tree plugins, loaded once (before fuzzing starts, so that libFuzzer sees their
// coverage counters): $IL_FUZZ_PLUGIN_DIR, else the build's plugin folder. Without either the
// registry is empty and validation reports every plugin as unknown.
inline il::PluginRegistry& registry() {
  static std::unique_ptr<il::PluginRegistry> reg = [] {
    const char* env = std::getenv("IL_FUZZ_PLUGIN_DIR");
    fs::path dir = env && *env ? fs::path(env) : fs::path(IL_FUZZ_PLUGIN_DIR);
    std::vector<fs::path> path;
    std::error_code ec;
    if (fs::is_directory(dir, ec)) path.push_back(dir);
    auto r = std::make_unique<il::PluginRegistry>(path);
    std::vector<std::string> errors;
    auto loaded = r->load_all(errors);
    for (const auto& e : errors) std::fprintf(stderr, "fuzz: plugin not loaded: %s\n", e.c_str());
    static bool said = false;
    if (!said) std::fprintf(stderr, "fuzz: %zu plugin(s) from %s\n", loaded.size(), dir.c_str());
    said = true;
    return r;
  }();
  return *reg;
}

}  // namespace il_fuzz
