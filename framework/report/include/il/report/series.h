// Metric series of runs and their reduction across runs, and the gnuplot plot elements that draw
// them (a line, with a 95 % CI band when there is one).
#pragma once
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "il/report/run_data.h"

namespace il::report {

struct Band {
  double x = 0, mean = 0, lo = 0, hi = 0;
  int n = 0;
};
// Values y per x from every run, reduced to mean and 95 % CI across runs (n = 1: lo = hi = mean).
std::vector<Band> aggregate(const std::vector<std::map<double, double>>& per_run);
// One stage's metric `key` against its step, or against the metric `xkey` of the same record.
std::map<double, double> series(const RunData& r, const std::string& stage, const std::string& key,
                                const std::string& xkey = "");
// The mean of the values present (finite), or nothing.
std::optional<double> mean_opt(const std::vector<std::optional<double>>& v);

// Plot elements of column `col` of `file` (x in column 1): a filled 95 % CI band from columns
// col+1, col+2 when `band`, then the line.
std::string band_elems(const std::string& file, int col, const std::string& color, const std::string& title, bool band,
                       const std::string& style = "linespoints pt 7 ps 0.6");
// Rows "x mean lo hi ..." of several band lists aligned on x (NaN where a list has no x).
std::string band_data(const std::string& header, const std::vector<std::vector<Band>>& cols);

inline constexpr const char* kBlue = "#1f77b4";
inline constexpr const char* kOrange = "#ff7f0e";
inline constexpr const char* kGreen = "#2ca02c";
inline constexpr const char* kRed = "#d62728";
inline constexpr const char* kPalette[] = {kBlue, kOrange, kGreen, kRed, "#9467bd", "#8c564b"};

}  // namespace il::report
