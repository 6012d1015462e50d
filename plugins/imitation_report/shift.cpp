// The distribution-shift diagnostic: its figure and the table of BC vs DAgger, measured.
#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <tuple>

#include "il/report/format.h"
#include "il/report/gnuplot.h"
#include "il/report/series.h"
#include "il/report/table.h"
#include "il/stats.h"
#include "study.h"

namespace imitation_report {

namespace fs = std::filesystem;
namespace gnuplot = il::gnuplot;
using namespace il::report;
using il::summarize;
using il::Summary;

// Shift records: x = dagger/round when logged, else round 0 (the BC diagnostic) or the DAgger step.
std::map<double, double> shift_series(const RunData& r, const std::string& key) {
  const std::string dagger = find_stages(r).dagger;
  std::map<double, double> m;
  for (const auto& rec : r.metrics) {
    std::optional<double> y, round;
    for (const auto& [k, v] : rec.values) {
      if (k == key) y = v;
      if (k == "dagger/round") round = v;
    }
    if (!y) continue;
    double x = round ? *round : rec.stage == dagger ? static_cast<double>(rec.step) : 0.0;
    m[x] = *y;
  }
  return m;
}

void shift_figure(Page& page) {
  std::vector<std::map<double, double>> ex, le;
  for (const auto& r : page.runs())
    ex.push_back(shift_series(r, "shift/expert_states_loss")),
        le.push_back(shift_series(r, "shift/learner_states_loss"));
  auto e = aggregate(ex), l = aggregate(le);
  if (e.empty() && l.empty())
    return page.missing("shift", "not in this run (no shift/expert_states_loss or shift/learner_states_loss metrics)");
  bool positive = true;
  for (const auto* v : {&e, &l})
    for (const auto& b : *v) positive = positive && b.lo > 0 && b.mean > 0;
  std::string body =
      "set datafile missing 'NaN'\nset grid\nset xlabel 'round (0 = BC)'\nset ylabel 'MSE to the expert''s action'\n"
      "set key top right\nset xtics 1\n";
  double xmin = 1e300, xmax = -1e300;
  for (const auto* v : {&e, &l})
    for (const auto& b : *v) xmin = std::min(xmin, b.x), xmax = std::max(xmax, b.x);
  body += "set xrange [" + gnuplot::number(xmin - 0.3) + ":" + gnuplot::number(xmax + 0.3) + "]\n";
  if (positive) body += "set yrange [0:*]\n";
  body += "set title " +
          gnuplot::text("Distribution shift: imitation loss on expert vs learner states" +
                        std::string(page.multi() ? " (mean, 95 % CI over runs)" : "")) +
          "\n";
  std::vector<std::string> el;
  if (!e.empty()) el.push_back(band_elems("shift.dat", 2, kGreen, "held-out expert states", page.multi()));
  if (!l.empty()) el.push_back(band_elems("shift.dat", 5, kRed, "learner's own states", page.multi()));
  body += "plot ";
  for (std::size_t i = 0; i < el.size(); ++i) body += (i ? ", " : "") + el[i];
  body += "\n";
  page.plot(
      {"shift", "Distribution-shift diagnostic", 800, 500, true,
       band_data("round | shift/expert_states_loss mean lo hi | shift/learner_states_loss mean lo hi", {e, l}), body},
      "Imitation loss (MSE to the expert's action) on held-out expert states and on the states the learner "
      "itself visits (labelled by the expert), for BC (round 0) and after each DAgger round. The gap is the "
      "distribution shift.");
}

ShiftNumbers shift_at(const RunData& r, bool last) {
  auto e = shift_series(r, "shift/expert_states_loss"), l = shift_series(r, "shift/learner_states_loss");
  ShiftNumbers s;
  if (l.empty() && e.empty()) return s;
  double x = last ? std::max(e.empty() ? -1e300 : e.rbegin()->first, l.empty() ? -1e300 : l.rbegin()->first)
                  : std::min(e.empty() ? 1e300 : e.begin()->first, l.empty() ? 1e300 : l.begin()->first);
  if (!last && x != 0) return s;  // no BC (round 0) diagnostic
  if (last && x == 0) return s;   // no DAgger round
  s.round = x;
  if (e.count(x)) s.expert = e[x];
  if (l.count(x)) s.learner = l[x];
  return s;
}

void shift_table(Page& page, const Roles& roles) {
  // What the method is expected to do about the shift, with the numbers measured here.
  auto reward_of = [&](const std::string& role) -> std::optional<double> {
    std::vector<std::optional<double>> v;
    for (const auto& r : page.runs())
      if (const auto* e = r.eval(role)) v.push_back(e->mean);
    return mean_opt(v);
  };
  auto measured = [&](bool last) -> std::string {
    std::vector<std::optional<double>> ex, le, ratio, round;
    for (const auto& r : page.runs()) {
      auto s = shift_at(r, last);
      ex.push_back(s.expert), le.push_back(s.learner), round.push_back(s.round);
      if (s.expert && s.learner && *s.expert > 0) ratio.push_back(*s.learner / *s.expert);
    }
    auto e = mean_opt(ex), l = mean_opt(le), q = mean_opt(ratio);
    if (!e && !l) return "not measured in " + std::string(page.multi() ? "these runs" : "this run");
    std::string s = (last ? "after round " + fmt("%.0f", mean_opt(round).value_or(0)) + ": " : std::string()) +
                    "learner-state loss " + fmt_opt("%.4g", l) + " vs expert-state loss " + fmt_opt("%.4g", e);
    if (q) s += " (ratio " + fmt("%.2f", *q) + "x)";
    if (page.multi()) s += ", means over runs";
    return s;
  };
  auto rw = [&](const std::string& role) {
    auto v = reward_of(role);
    return v ? fmt("%.2f", *v) : std::string("—");
  };
  const std::vector<std::string> qh = {"Method", "Distribution shift (expected)", "Measured here", "Mean reward"};
  std::vector<Row> q = {
      {{"BC", "suffers from it: trained on expert states only, its errors compound on states the expert never visits",
        measured(false), rw(roles.bc)}},
      {{"DAgger", "mitigates it: the expert labels the states the learner itself visits, which are aggregated",
        measured(true), rw(roles.dagger)}}};
  page.add_section(
      Page::Place::Body,
      {"Distribution shift",
       md_table(qh, q, 3) + "\nLoss: MSE to the expert's action; ratio > 1 means the learner does worse on its own "
                            "states than on the expert's (the shift).\n",
       html_table(qh, q, 3) + "<p class=\"note\">Loss: MSE to the expert's action; ratio &gt; 1 means the learner does "
                              "worse on its own states than on the expert's (the shift).</p>\n"});
}

}  // namespace imitation_report
