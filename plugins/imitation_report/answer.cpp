// The study's answer up front, from the same numbers as the tables.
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
using il::Difference;
using il::summarize;
using il::Summary;
using il::welch_difference;

// The question of the study in a few sentences, from the same numbers as the tables: is DAgger's
// reward above BC's (Welch 95 % interval of the difference over episodes; over runs, paired by
// run), how far each is from the expert, and the shift ratio before and after DAgger.
void answer_section(Page& page, const Roles& roles) {
  struct Line {
    std::string lead, rest;
  };
  std::vector<Line> lines;
  // Per-episode rewards (one run) or per-run means (several runs) of a role, paired by run.
  auto samples = [&](const std::string& role) {
    std::vector<double> v;
    if (!page.multi()) {
      if (const auto* e = page.runs()[0].eval(role)) v = e->rewards;
    } else {
      for (const auto& r : page.runs())
        if (const auto* e = r.eval(role)) v.push_back(e->mean);
    }
    return v;
  };
  auto diff = [&](const std::string& a, const std::string& b) -> std::optional<Difference> {
    auto x = samples(a), y = samples(b);
    if (x.empty() || y.empty()) return std::nullopt;
    if (!page.multi()) {
      // The evaluators ran the same seeds (tracks): pair the episodes by seed.
      const auto *ea = page.runs()[0].eval(a), *eb = page.runs()[0].eval(b);
      if (ea->seeds.size() == x.size() && ea->seeds == eb->seeds && x.size() == y.size() && x.size() > 1) {
        std::vector<double> d(x.size());
        for (std::size_t i = 0; i < x.size(); ++i) d[i] = x[i] - y[i];
        Summary sd = summarize(d);
        return Difference{sd.mean, sd.ci95_low, sd.ci95_high, double(sd.n - 1)};
      }
      return welch_difference(x, y);
    }
    // Runs are paired (same seed, same run): the interval of the per-run differences.
    std::vector<double> d;
    for (const auto& r : page.runs())
      if (const auto* ea = r.eval(a), *eb = r.eval(b); ea && eb) d.push_back(ea->mean - eb->mean);
    if (d.empty()) return std::nullopt;
    Summary sd = summarize(d);
    return Difference{sd.mean, sd.ci95_low, sd.ci95_high, double(sd.n - 1)};
  };
  auto ci = [](const Difference& d) {
    return fmt("%+.1f", d.diff) + " (95 % CI [" + fmt("%.1f", d.lo) + ", " + fmt("%.1f", d.hi) + "])";
  };
  auto over = [&](const std::string& a, const std::string& b) -> std::string {
    if (page.multi()) return " over " + std::to_string(page.runs().size()) + " runs, paired by run";
    const auto *ea = page.runs()[0].eval(a), *eb = page.runs()[0].eval(b);
    return ea && eb && !ea->seeds.empty() && ea->seeds == eb->seeds ? ", paired by evaluation seed"
                                                                    : ", Welch interval over episodes";
  };
  auto mean_of = [&](const std::string& role) -> std::optional<double> {
    auto v = samples(role);
    if (v.empty()) return std::nullopt;
    return summarize(v).mean;
  };
  auto rel = [&](const Difference& d) {
    auto m = mean_of(roles.expert);
    return m && *m != 0 ? " = " + fmt("%.1f", 100 * std::fabs(d.diff / *m)) + " % of the expert's reward"
                        : std::string();
  };
  if (auto d = diff(roles.dagger, roles.bc)) {
    if (d->lo > 0)
      lines.push_back(
          {"Yes: DAgger beats BC.", "DAgger - BC reward " + ci(*d) + over(roles.dagger, roles.bc) + rel(*d) + "."});
    else if (d->hi < 0)
      lines.push_back(
          {"No: BC beats DAgger.", "DAgger - BC reward " + ci(*d) + over(roles.dagger, roles.bc) + rel(*d) + "."});
    else
      lines.push_back(
          {"No significant difference between DAgger and BC.",
           "DAgger - BC reward " + ci(*d) + over(roles.dagger, roles.bc) + rel(*d) + "; the interval contains 0."});
  } else {
    lines.push_back({"Not answered:", std::string("the ") + (page.multi() ? "runs lack" : "run lacks") +
                                          " a BC or a DAgger evaluation."});
  }
  auto ex = diff(roles.bc, roles.expert), dx = diff(roles.dagger, roles.expert);
  auto me = mean_of(roles.expert), mb = mean_of(roles.bc), md = mean_of(roles.dagger);
  auto vs_expert = [&](const char* name, const std::string& role, const std::optional<Difference>& d,
                       const std::optional<double>& m) {
    if (!d || !me || !m) return;
    std::string where = d->hi < 0   ? "below the expert"
                        : d->lo > 0 ? "above the expert"
                                    : "not significantly different from the expert";
    lines.push_back({std::string(name) + " vs expert:", fmt("%.1f", *m) + " against " + fmt("%.1f", *me) + ", " +
                                                            where + " (" + name + " - expert " + ci(*d) +
                                                            over(role, roles.expert) + ")."});
  };
  vs_expert("BC", roles.bc, ex, mb);
  vs_expert("DAgger", roles.dagger, dx, md);
  if (ex && ex->hi < 0 && me && mb && md)
    lines.push_back({"Gap closed:",
                     "DAgger recovers " + fmt("%.0f", 100 * (*md - *mb) / (*me - *mb)) + " % of the expert - BC gap."});
  auto ratio = [&](bool last) -> std::optional<double> {
    std::vector<std::optional<double>> q;
    for (const auto& r : page.runs()) {
      auto sh = shift_at(r, last);
      if (sh.expert && sh.learner && *sh.expert > 0) q.push_back(*sh.learner / *sh.expert);
    }
    return mean_opt(q);
  };
  if (auto r0 = ratio(false)) {
    std::string s = "BC's imitation loss on the states it visits itself is " + fmt("%.1f", *r0) +
                    "x its loss on held-out expert states";
    if (auto r1 = ratio(true)) s += "; after the last DAgger round the learner's ratio is " + fmt("%.1f", *r1) + "x";
    lines.push_back({"Distribution shift:", s + "."});
  }
  Section s{"Did DAgger fix BC's distribution shift?", "", "<ul>\n"};
  for (const auto& l : lines) {
    s.markdown += "- **" + l.lead + "** " + l.rest + "\n";
    s.html += "<li><strong>" + html_escape(l.lead) + "</strong> " + html_escape(l.rest) + "</li>\n";
  }
  s.html += "</ul>\n";
  page.add_section(Page::Place::Lead, std::move(s));
}

}  // namespace imitation_report
