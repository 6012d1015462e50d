// Numbers and text as reports show them (tables, prose) and HTML escaping.
#pragma once
#include <optional>
#include <string>

namespace il::report {

std::string fmt(const char* printf_format, double v);                            // "—" for what is not finite
std::string fmt_opt(const char* printf_format, const std::optional<double>& v);  // "—" when absent
std::string pct(const std::optional<double>& rate);                              // 0.25 -> "25 %"
std::string wall_str(const std::optional<double>& seconds);                      // "12.0 s", "3.5 min"
std::string count_str(const std::optional<double>& v);                           // "%.0f" or "—"
std::string html_escape(const std::string& s);

}  // namespace il::report
