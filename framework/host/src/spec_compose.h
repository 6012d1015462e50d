// Composed specs: a mapping's `include:` files are read and merged under its own keys before
// validation (docs/specs.md has the rule). Internal to il_host.
#pragma once
#include <yaml-cpp/yaml.h>

#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "il/error.h"

namespace il::detail {

// A spec is a page of YAML; anything this large is not one (and would only be parsed slowly).
// With includes, the limit holds for all the files read together.
inline constexpr std::uintmax_t kMaxSpecBytes = std::uintmax_t{16} << 20;
inline constexpr int kMaxIncludeDepth = 16;  // a file including a file including ... 16 deep
inline constexpr int kMaxIncludeFiles = 64;  // files read for one spec, the spec itself excluded

// One spec with its includes merged in.
struct ComposedSpec {
  YAML::Node root;
  // Which file holds each value: key path ("bc.epochs"; "" is the root) -> that file, and the
  // position of the mapping at that path when merging had to copy it (line -1 otherwise: the
  // node's own position holds). A value's file is that of its longest recorded prefix.
  std::map<std::string, SourceLoc> origin;
  std::vector<std::string> includes;  // the files included, as named in messages, in reading order
  // Every node holder the composition made: `root` may point into any of their memories, so
  // keep this object alive while `root` (or a node taken from it) is in use (spec_compose.cpp).
  std::vector<YAML::Node> keep_alive;
};

// Parses `text` (malformed YAML, duplicate keys and alias bombs are errors labelled `label`),
// then reads and merges its includes, relative paths against `dir`. Throws SpecErrors.
ComposedSpec compose_spec(const std::string& text, const std::string& label, const std::filesystem::path& dir);

// The recorded origin of the value at `key_path` (its longest recorded prefix); `exact` tells
// whether it was recorded for `key_path` itself. Null when nothing is recorded.
const SourceLoc* origin_of(const std::map<std::string, SourceLoc>& origin, const std::string& key_path,
                           bool* exact = nullptr);

// YAML::Load with a SpecError naming `label`, line and column on malformed input.
YAML::Node parse_yaml(const std::string& text, const std::string& label);

}  // namespace il::detail
