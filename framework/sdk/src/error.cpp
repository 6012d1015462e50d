#include "il/error.h"

#include <algorithm>
#include <cstdio>

namespace il {

std::string printable(const std::string& s) {
  std::string out;
  for (unsigned char c : s) {
    if (c == '\n') {
      out += "\\n";
    } else if (c == '\t') {
      out += "\\t";
    } else if (c < 0x20 || c == 0x7f) {
      char b[8];
      std::snprintf(b, sizeof b, "\\x%02x", c);
      out += b;
    } else {
      out += static_cast<char>(c);
    }
  }
  return out;
}

std::string error_message(const std::exception& e) {
  std::string m = e.what();
  // libtorch: "<message>\nException raised from <function> at <file>:<line> (most recent call first):\n<frames>"
  for (const char* marker : {"\nException raised from ", "Exception raised from "}) {
    auto p = m.find(marker);
    if (p != std::string::npos) {
      m.erase(p);
      break;
    }
  }
  while (!m.empty() && (m.back() == '\n' || m.back() == ' ')) m.pop_back();
  return m;
}

std::string SourceLoc::str() const {
  std::string s = file.empty() ? "<input>" : file;
  if (line > 0) {
    s += ":" + std::to_string(line);
    if (column > 0) s += ":" + std::to_string(column);
  }
  return s;
}

static std::string render(const SourceLoc& loc, const std::string& key, const std::string& message) {
  std::string s = loc.str() + ": error: ";
  if (!key.empty()) s += key + ": ";
  return s + message;
}

SpecError::SpecError(SourceLoc loc, std::string key, std::string message)
    : Error(render(loc, key, message)), loc_(std::move(loc)), key_(std::move(key)), message_(std::move(message)) {}

static std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> prev(b.size() + 1), cur(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) prev[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    cur[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j)
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1)});
    std::swap(prev, cur);
  }
  return prev[b.size()];
}

std::string closest_match(const std::string& word, const std::vector<std::string>& candidates) {
  std::string best;
  std::size_t best_d = std::string::npos;
  for (const auto& c : candidates) {
    std::size_t d = edit_distance(word, c);
    if (d < best_d) best_d = d, best = c;
  }
  // Close enough to be a typo: a third of the word, at least 2 edits; or a prefix.
  std::size_t limit = std::max<std::size_t>(2, word.size() / 3);
  if (best_d <= limit) return best;
  for (const auto& c : candidates)
    if (!word.empty() && c.rfind(word, 0) == 0) return c;
  return "";
}

SpecErrors::SpecErrors(std::vector<SpecError> errors)
    : Error([&] {
        std::string s;
        for (const auto& e : errors) s += (s.empty() ? "" : "\n") + std::string(e.what());
        return s;
      }()),
      errors_(std::move(errors)) {}

}  // namespace il
