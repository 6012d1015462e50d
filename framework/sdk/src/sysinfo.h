// The clock, the host's name and SHA-256: for the metric sinks' file names here and, through the
// host's run.json and the sweep's manifests, for provenance. Internal (not a plugin-facing header).
#pragma once
#include <filesystem>
#include <string>
#include <string_view>

namespace il::detail {

std::string utc_now();    // "2026-12-16T20:00:00Z"
std::string host_name();  // gethostname(), "unknown" when it fails

std::string sha256_hex(std::string_view data);
std::string sha256_file(const std::filesystem::path& file);  // throws il::Error naming the file

}  // namespace il::detail
