// The DAgger learning curve and, over several runs, reward against the expert-label budget.
#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <tuple>

#include "il/report/format.h"
#include "il/report/gnuplot.h"
#include "il/report/series.h"
#include "il/stats.h"
#include "study.h"

namespace imitation_report {

namespace fs = std::filesystem;
namespace gnuplot = il::gnuplot;
using namespace il::report;
using il::summarize;
using il::Summary;

void dagger_figure(Page& page, const Roles& roles) {
  std::vector<std::map<double, double>> mean, lo, hi, labels;
  for (const auto& r : page.runs()) {
    mean.push_back(series(r, find_stages(r).dagger, "eval/mean_reward", "dagger/round"));
    lo.push_back(series(r, find_stages(r).dagger, "eval/ci95_low", "dagger/round"));
    hi.push_back(series(r, find_stages(r).dagger, "eval/ci95_high", "dagger/round"));
    labels.push_back(series(r, find_stages(r).dagger, "dagger/labels", "dagger/round"));
  }
  auto m = aggregate(mean);
  if (m.empty())
    return page.missing("dagger_curve", "not in this run (no DAgger stage with dagger/round and eval/mean_reward)");
  bool band = page.multi();
  if (!page.multi()) {  // one run: the evaluation's own 95 % CI over episodes
    for (auto& b : m) {
      auto l = lo[0].find(b.x), h = hi[0].find(b.x);
      if (l != lo[0].end() && h != hi[0].end()) b.lo = l->second, b.hi = h->second, band = true;
    }
  }
  auto lab = aggregate(labels);
  std::string data = band_data("round | eval/mean_reward mean lo hi | dagger/labels mean lo hi", {m, lab});
  std::string body =
      "set datafile missing 'NaN'\nset grid\nset xlabel 'DAgger round'\nset ylabel 'mean evaluation reward'\n"
      "set key below horizontal\nset xtics 1\n";
  body += "set title " +
          gnuplot::text(std::string("DAgger learning curve") +
                        (page.multi() ? " (mean and 95 % CI over runs)" : " (95 % CI over evaluation episodes)")) +
          "\n";
  std::string base;
  double xmin = m.front().x, xmax = m.back().x;
  body += "set xrange [" + gnuplot::number(xmin - 0.3) + ":" + gnuplot::number(xmax + 0.3) + "]\n";
  int obj = 1;
  double ylo = 1e300, yhi = -1e300;  // the y range holds the curve, its band and the baselines' means
  for (const auto& b : m)
    for (double v : {b.mean, band ? b.lo : b.mean, band ? b.hi : b.mean})
      if (std::isfinite(v)) ylo = std::min(ylo, v), yhi = std::max(yhi, v);
  for (const auto& [role, color, name] :
       {std::tuple{roles.expert, kGreen, "expert"}, std::tuple{roles.bc, kRed, "BC"}}) {
    std::vector<double> means;
    double clo = 0, chi = 0;
    for (const auto& r : page.runs())
      if (const auto* e = r.eval(role)) means.push_back(e->mean), clo = e->ci_lo, chi = e->ci_hi;
    if (means.empty()) continue;
    Summary s = summarize(means);
    if (s.n > 1) clo = s.ci95_low, chi = s.ci95_high;
    if (std::isfinite(clo) && std::isfinite(chi))
      body += "set object " + std::to_string(obj++) + " rect from graph 0, first " + gnuplot::number(clo) +
              " to graph 1, first " + gnuplot::number(chi) + " fc rgb '" + color +
              "' fs transparent solid 0.12 noborder behind\n";
    base += ", " + gnuplot::number(s.mean) + " with lines dt 2 lw 2 lc rgb '" + color + "' title " +
            gnuplot::text(std::string(name) + " " + fmt("%.1f", s.mean));
    ylo = std::min(ylo, s.mean), yhi = std::max(yhi, s.mean);
  }
  if (ylo < yhi) {
    double pad = 0.06 * (yhi - ylo);
    body += "set yrange [" + gnuplot::number(ylo - pad) + ":" + gnuplot::number(yhi + pad) + "]\n";
  }
  body += "plot " + band_elems("dagger_curve.dat", 2, kBlue, "DAgger", band) + base + "\n";
  page.plot({"dagger_curve", "DAgger learning curve", 800, 500, true, data, body},
            "Mean evaluation reward after each DAgger round, with its 95 % CI band; dashed: the expert's and BC's "
            "mean (shaded: their 95 % CI).");
}

// Several runs: reward against the number of expert labels, one point per run and method (the
// classic DAgger plot when the runs differ in their label budgets).
void label_budget_figure(Page& page, const Roles& roles) {
  if (!page.multi()) return;
  std::string data = "# one block per method (gnuplot index i): expert labels, mean reward, ci95_low, ci95_high, run\n";
  std::string pl = "plot ";
  int block = 0;
  std::set<double> xs;
  for (const auto& [role, color, name] :
       {std::tuple{roles.bc, kRed, "BC"}, std::tuple{roles.dagger, kBlue, "DAgger"}}) {
    std::string rows;
    for (const auto& r : page.runs())
      if (const auto* e = r.eval(role); e && e->labels && *e->labels > 0) {
        rows += gnuplot::number(*e->labels) + " " + gnuplot::number(e->mean) + " " + gnuplot::number(e->ci_lo) + " " +
                gnuplot::number(e->ci_hi) + " " + r.dir.filename().string() + "\n";
        xs.insert(*e->labels);
      }
    if (rows.empty()) continue;
    if (block) data += "\n\n", pl += ", ";
    data += "# " + std::string(name) + "\n" + rows;
    pl += "'label_budget.dat' index " + std::to_string(block) + " using 1:2:3:4 with yerrorbars pt 7 lc rgb '" + color +
          "' title " + gnuplot::text(std::string(name) + " (95 % CI over episodes)");
    ++block;
  }
  if (block == 0 || xs.size() < 2)
    return page.missing("label_budget", "not in these runs (no BC/DAgger label counts that differ)");
  std::string body =
      "set grid\nset key below horizontal\nset xlabel 'expert labels used'\nset ylabel 'mean evaluation reward'\n"
      "set offsets graph 0.05, graph 0.05, 0, 0\n";
  body += "set title 'Reward against the expert-label budget (one point per run)'\n";
  std::vector<double> expert;
  for (const auto& r : page.runs())
    if (const auto* e = r.eval(roles.expert)) expert.push_back(e->mean);
  if (!expert.empty()) {
    double m = summarize(expert).mean;
    pl += ", " + gnuplot::number(m) + " with lines dt 2 lw 2 lc rgb '" + kGreen + "' title 'expert (mean over runs) " +
          fmt("%.1f", m) + "'";
  }
  body += pl + "\n";
  page.plot({"label_budget", "Label budget", 800, 500, true, data, body},
            "Mean evaluation reward of BC and DAgger against the number of expert labels each used, one point per "
            "run (bars: the evaluation's 95 % CI); dashed: the expert's mean over runs.");
}

}  // namespace imitation_report
