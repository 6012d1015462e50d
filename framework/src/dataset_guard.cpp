// Dataset::load: reads the file in a child process before reading it here (see dataset.h).
#include "il/dataset.h"

namespace il {

Dataset Dataset::load(const std::filesystem::path& path, const std::vector<std::string>& parts) {
  return load_in_process(path, parts);
}

}  // namespace il
