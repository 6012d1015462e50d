// Dataset::load reads the file in a child process first. libhdf5 (1.10.8 in Debian 12) crashes,
// asks for absurd allocations or loops on crafted files (docs/reliability.md, finding F3), and none
// of that can be detected before libhdf5 parses the file. Only a file the child read completely is
// read again here; the second read finds the file in the page cache (decompression is its cost).
#include <algorithm>

#include "il/dataset.h"
#include "isolate.h"

namespace il {

Dataset Dataset::load(const std::filesystem::path& path, const std::vector<std::string>& parts) {
  // Generous for any real file (gzip inflates well over 100 MB/s); what stops libhdf5's loops.
  std::error_code ec;
  const auto bytes = std::filesystem::file_size(path, ec);
  const unsigned cpu_seconds = 60 + (ec ? 0 : static_cast<unsigned>(std::min<std::uintmax_t>(bytes >> 22, 1u << 20)));
  detail::run_isolated(path.string(), "libhdf5 reading the dataset", cpu_seconds,
                       [&] { (void)load_in_process(path, parts); });
  return load_in_process(path, parts);
}

}  // namespace il
