#include "il/report/format.h"

#include <cmath>
#include <cstdio>

namespace il::report {

std::string fmt(const char* f, double v) {
  if (!std::isfinite(v)) return "—";
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}
std::string fmt_opt(const char* f, const std::optional<double>& v) { return v ? fmt(f, *v) : "—"; }
std::string pct(const std::optional<double>& v) { return v ? fmt("%.0f %%", *v * 100) : "—"; }
std::string wall_str(const std::optional<double>& s) {
  if (!s) return "—";
  if (*s < 120) return fmt("%.1f s", *s);
  return fmt("%.1f min", *s / 60);
}
std::string count_str(const std::optional<double>& v) { return v ? fmt("%.0f", *v) : "—"; }
std::string html_escape(const std::string& s) {
  std::string o;
  for (char c : s) {
    if (c == '&')
      o += "&amp;";
    else if (c == '<')
      o += "&lt;";
    else if (c == '>')
      o += "&gt;";
    else if (c == '"')
      o += "&quot;";
    else
      o += c;
  }
  return o;
}

}  // namespace il::report
