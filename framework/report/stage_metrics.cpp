// The generic "Stage metrics" figures: for each stage that logged a metric at two steps or more,
// its metrics against step (mean and 95 % CI over runs for several). Metrics with the same last
// name part share a panel (train/loss and val/loss: "loss"), so a training and a validation curve
// are drawn together; at most kMaxPanels panels per stage (the densest), the rest named in the
// caption.
#include <algorithm>
#include <cmath>
#include <set>

#include "il/report/series.h"
#include "sections.h"

namespace il::report {

namespace {

constexpr std::size_t kMaxPanels = 12;

std::string panel_of(const std::string& key) {
  auto slash = key.rfind('/');
  return slash == std::string::npos ? key : key.substr(slash + 1);
}

// The stage's metric keys in the order first logged, and whether any run logged one at 2+ steps.
std::vector<std::string> curve_keys(const std::vector<RunData>& runs, const std::string& stage) {
  std::vector<std::string> keys;
  std::set<std::string> curves;
  for (const auto& r : runs) {
    std::map<std::string, std::set<int64_t>> steps;
    for (const auto& rec : r.metrics) {
      if (rec.stage != stage) continue;
      for (const auto& [k, v] : rec.values) {
        if (std::find(keys.begin(), keys.end(), k) == keys.end()) keys.push_back(k);
        if (std::isfinite(v)) steps[k].insert(rec.step);
      }
    }
    for (const auto& [k, s] : steps)
      if (s.size() >= 2) curves.insert(k);
  }
  std::vector<std::string> out;
  for (const auto& k : keys)
    if (curves.count(k)) out.push_back(k);
  return out;
}

void stage_figure(Page& page, const std::string& stage, const std::vector<std::string>& keys) {
  const auto& runs = page.runs();
  std::vector<std::vector<Band>> cols;
  std::string header = "step";
  for (const auto& k : keys) {
    std::vector<std::map<double, double>> per;
    for (const auto& r : runs) per.push_back(series(r, stage, k));
    cols.push_back(aggregate(per));
    header += " | " + k + " mean lo hi";
  }
  // Panels in the order first logged, then the densest first (a per-epoch loss before per-round
  // figures) and those sharing a name (train/loss + val/loss) before single ones; the first
  // kMaxPanels are drawn.
  std::vector<std::string> panels;
  std::map<std::string, std::vector<std::size_t>> members;  // panel -> key indices
  for (std::size_t i = 0; i < keys.size(); ++i) {
    const std::string p = panel_of(keys[i]);
    if (!members.count(p)) panels.push_back(p);
    members[p].push_back(i);
  }
  auto points = [&](const std::string& p) {
    std::size_t n = 0;
    for (std::size_t i : members[p]) n = std::max(n, cols[i].size());
    return n;
  };
  std::stable_sort(panels.begin(), panels.end(), [&](const std::string& a, const std::string& b) {
    if (points(a) != points(b)) return points(a) > points(b);
    return members[a].size() > members[b].size();
  });
  std::vector<std::string> left_out;
  for (std::size_t i = kMaxPanels; i < panels.size(); ++i)
    for (std::size_t k : members[panels[i]]) left_out.push_back(keys[k]);
  if (panels.size() > kMaxPanels) panels.resize(kMaxPanels);
  const std::string name = "stage_" + stage, file = name + ".dat";
  std::string plugin;
  for (const auto& r : runs)
    if (auto it = r.plugin.find(stage); it != r.plugin.end() && !it->second.empty()) plugin = it->second;
  const int n = static_cast<int>(panels.size());
  const int ncol = std::min(n, 3), nrow = (n + ncol - 1) / ncol;
  const std::string title = "Stage " + stage + (plugin.empty() ? "" : " (" + plugin + ")");
  std::string body = "set datafile missing 'NaN'\nset grid\nset xlabel 'step'\n";
  if (n > 1)
    body += "set multiplot layout " + std::to_string(nrow) + "," + std::to_string(ncol) + " title " +
            gnuplot::text(title + (page.multi() ? " (mean and 95 % CI over runs)" : "")) + "\n";
  for (const auto& p : panels) {
    const auto& idx = members[p];
    body += "set title " + gnuplot::text(n > 1 ? p : title + ": " + p) + "\n";
    body += idx.size() > 1 ? "set key top right\n" : "set key off\n";
    body += "plot ";
    for (std::size_t j = 0; j < idx.size(); ++j)
      body +=
          (j ? ", " : "") + band_elems(file, 2 + 3 * static_cast<int>(idx[j]), kPalette[j % 6], keys[idx[j]],
                                       page.multi(), cols[idx[j]].size() > 60 ? "lines" : "linespoints pt 7 ps 0.5");
    body += "\n";
  }
  if (n > 1) body += "unset multiplot\n";
  std::string caption = "Metrics the stage " + stage + " logged (metrics.jsonl) against its step";
  caption += page.multi() ? ", mean and 95 % CI over runs." : ".";
  if (!left_out.empty()) {
    caption += " Not drawn (more than " + std::to_string(kMaxPanels) + " panels):";
    for (const auto& k : left_out) caption += " " + k;
    caption += ".";
  }
  page.plot({name, title, std::max(800, 400 * ncol), std::max(500, 300 * nrow), true, band_data(header, cols), body},
            caption, "Stage metrics");
}

}  // namespace

void stage_metrics(Page& page) {
  std::vector<std::string> stages;
  for (const auto& r : page.runs())
    for (const auto& s : r.stages)
      if (std::find(stages.begin(), stages.end(), s) == stages.end()) stages.push_back(s);
  for (const auto& s : stages)
    if (auto keys = curve_keys(page.runs(), s); !keys.empty()) stage_figure(page, s, keys);
}

}  // namespace il::report
