#include "il/report/series.h"

#include <cmath>

#include "il/report/gnuplot.h"
#include "il/stats.h"

namespace il::report {

std::vector<Band> aggregate(const std::vector<std::map<double, double>>& per_run) {
  std::map<double, std::vector<double>> by_x;
  for (const auto& m : per_run)
    for (const auto& [x, y] : m)
      if (std::isfinite(y)) by_x[x].push_back(y);
  std::vector<Band> out;
  for (const auto& [x, ys] : by_x) {
    Summary s = summarize(ys);
    Band b{x, s.mean, s.mean, s.mean, s.n};
    if (s.n > 1) b.lo = s.ci95_low, b.hi = s.ci95_high;
    out.push_back(b);
  }
  return out;
}

std::map<double, double> series(const RunData& r, const std::string& stage, const std::string& key,
                                const std::string& xkey) {
  std::map<double, double> m;
  if (stage.empty()) return m;
  for (const auto& rec : r.metrics) {
    if (rec.stage != stage) continue;
    std::optional<double> x, y;
    if (xkey.empty()) x = static_cast<double>(rec.step);
    for (const auto& [k, v] : rec.values) {
      if (k == key) y = v;
      if (!xkey.empty() && k == xkey) x = v;
    }
    if (x && y) m[*x] = *y;
  }
  return m;
}

std::optional<double> mean_opt(const std::vector<std::optional<double>>& v) {
  double s = 0;
  int n = 0;
  for (const auto& x : v)
    if (x && std::isfinite(*x)) s += *x, ++n;
  if (n == 0) return std::nullopt;
  return s / n;
}

std::string band_elems(const std::string& file, int col, const std::string& color, const std::string& title, bool band,
                       const std::string& style) {
  std::string s;
  std::string c = std::to_string(col);
  if (band)
    s += gnuplot::quote(file) + " using 1:" + std::to_string(col + 1) + ":" + std::to_string(col + 2) +
         " with filledcurves fc rgb '" + color + "' fs transparent solid 0.2 noborder title " +
         gnuplot::text(title + " 95 % CI") + ", ";
  s += gnuplot::quote(file) + " using 1:" + c + " with " + style + " lw 2 lc rgb '" + color + "' title " +
       gnuplot::text(title);
  return s;
}

std::string band_data(const std::string& header, const std::vector<std::vector<Band>>& cols) {
  using gnuplot::number;
  std::map<double, std::vector<const Band*>> rows;
  for (std::size_t c = 0; c < cols.size(); ++c)
    for (const auto& b : cols[c]) {
      auto& v = rows[b.x];
      v.resize(cols.size(), nullptr);
      v[c] = &b;
    }
  std::string d = "# " + header + "\n";
  for (auto& [x, v] : rows) {
    v.resize(cols.size(), nullptr);
    d += number(x);
    for (const Band* b : v) d += b ? " " + number(b->mean) + " " + number(b->lo) + " " + number(b->hi) : " NaN NaN NaN";
    d += "\n";
  }
  return d;
}

}  // namespace il::report
