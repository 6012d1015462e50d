// The generic figure of the evaluations: a boxplot of their episode rewards.
#include <map>

#include "il/report/series.h"
#include "sections.h"

namespace il::report {

void rewards_boxplot(Page& page) {
  const auto& runs = page.runs();
  std::vector<std::pair<std::string, std::vector<double>>> groups;
  {  // in the runs' evaluation order: the declared roles first (RunData::evals)
    std::map<std::string, std::vector<double>> by_label;
    std::vector<std::string> order;
    for (const auto& r : runs)
      for (const auto& e : r.evals)
        if (!e.rewards.empty()) {
          const std::string& l = e.title;
          if (!by_label.count(l)) order.push_back(l);
          auto& v = by_label[l];
          v.insert(v.end(), e.rewards.begin(), e.rewards.end());
        }
    for (const auto& l : order) groups.emplace_back(l, by_label[l]);
  }
  if (groups.empty()) return page.missing("rewards_boxplot", "not in this run (no eval.json with per_episode rewards)");
  std::string data = "# episode rewards, one block per policy (gnuplot index i):";
  for (const auto& g : groups) data += " " + g.first;
  data += "\n";
  std::string xt = "set xtics (";
  std::string pl = "plot ";
  const char* colors[] = {kGreen, kRed, kBlue, kOrange, kPalette[4], kPalette[5]};
  for (std::size_t i = 0; i < groups.size(); ++i) {
    if (i) data += "\n\n";
    data += "# " + groups[i].first + " (" + std::to_string(groups[i].second.size()) + " episodes)\n";
    for (double v : groups[i].second) data += gnuplot::number(v) + "\n";
    std::string label = groups[i].first + " (n=" + std::to_string(groups[i].second.size()) + ")";
    xt += (i ? ", " : "") + gnuplot::text(label) + " " + std::to_string(i + 1);
    pl += std::string(i ? ", " : "") + "'rewards_boxplot.dat' index " + std::to_string(i) + " using (" +
          std::to_string(i + 1) + "):1 with boxplot lc rgb '" + colors[i % 6] + "' notitle";
  }
  std::string body =
      "set style boxplot outliers pointtype 7\nset style fill solid 0.35 border -1\nset boxwidth 0.5\n"
      "set grid ytics\nset key off\nset ylabel 'episode reward'\n";
  body += xt + ") scale 0\nset xrange [0.4:" + std::to_string(groups.size()) + ".6]\n";
  body += "set title " +
          gnuplot::text("Evaluation episode rewards" + std::string(page.multi() ? " (all runs pooled)" : "")) + "\n";
  body += pl + "\n";
  page.plot({"rewards_boxplot", "Episode rewards", 800, 500, true, data, body},
            "Boxplot of evaluation episode rewards per policy (box: quartiles, whiskers: 1.5 IQR, points: outliers), "
            "from each evaluator's eval.json.");
}

}  // namespace il::report
