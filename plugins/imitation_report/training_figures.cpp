// The expert's and BC's training figures: the PPO grid (SB3's train/* keys) and BC's loss.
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

namespace {

void ppo_grid(Page& page) {
  struct Panel {
    const char* key;
    const char* title;
  };
  const Panel panels[] = {{"train/std", "action std (train/std)"}, {"train/explained_variance", "explained variance"},
                          {"train/value_loss", "value loss"},      {"train/entropy_loss", "entropy loss"},
                          {"train/approx_kl", "approx KL"},        {"train/clip_fraction", "clip fraction"}};
  bool any = false;
  std::vector<std::vector<Band>> cols;
  std::optional<double> target_kl;
  for (const auto& p : panels) {
    std::vector<std::map<double, double>> per;
    for (const auto& r : page.runs()) per.push_back(series(r, find_stages(r).ppo, p.key));
    cols.push_back(aggregate(per));
    any = any || !cols.back().empty();
  }
  for (const auto& r : page.runs())
    if (find_stages(r).target_kl) target_kl = find_stages(r).target_kl;
  if (!any) return page.missing("ppo_metrics", "not in this run (no stage logged train/approx_kl)");
  std::string header = "timesteps";
  for (const auto& p : panels) header += std::string(" | ") + p.key + " mean lo hi";
  std::string body =
      "set datafile missing 'NaN'\nset autoscale xfixmax\nset multiplot layout 2,3 title " +
      gnuplot::text(std::string("PPO expert training") + (page.multi() ? " (mean and 95 % CI over runs)" : "") +
                    " — stage " + find_stages(page.runs()[0]).ppo) +
      "\nset grid\nset xlabel 'timesteps'\n";
  double xmax = 0;
  for (const auto& c : cols)
    for (const auto& b : c) xmax = std::max(xmax, b.x);
  if (xmax > 0) {  // about 4 ticks at 1, 2 or 5 x 10^k
    double raw = xmax / 4, mag = std::pow(10.0, std::floor(std::log10(raw)));
    double step = raw / mag < 2 ? mag : raw / mag < 5 ? 2 * mag : 5 * mag;
    if (step < 1) step = 1;
    // Explicit labels: gnuplot's '%.0s%c' prints 1.5M as "2M".
    std::string xt;
    for (double x = 0; x <= xmax * (1 + 1e-9); x += step) {
      const char* unit = x >= 1e6 ? "M" : x >= 1e3 ? "k" : "";
      const double v = x >= 1e6 ? x / 1e6 : x >= 1e3 ? x / 1e3 : x;
      xt += (xt.empty() ? "" : ", ") + gnuplot::quote(fmt("%g", v) + unit) + " " + gnuplot::number(x);
    }
    body += "set xtics (" + xt + ")\n";
  }
  for (std::size_t i = 0; i < cols.size(); ++i) {
    body += "set title " + gnuplot::text(panels[i].title) + "\n";
    if (cols[i].empty()) {
      body +=
          "set key off\nset label 1 'not logged' at graph 0.5,0.5 center\nset xrange [0:1]\nset yrange [0:1]\n"
          "plot 2 notitle\nunset label 1\nset autoscale\nset autoscale xfixmax\n";
      continue;
    }
    int col = 2 + static_cast<int>(i) * 3;
    bool kl = std::string(panels[i].key) == "train/approx_kl" && target_kl;
    body += kl ? "set key top right\nset offsets 0, 0, graph 0.3, 0\n" : "set key off\nset offsets 0, 0, 0, 0\n";
    body += "plot " + band_elems("ppo_metrics.dat", col, kBlue, "mean", page.multi(), "lines");
    if (kl)
      body += ", " + gnuplot::number(*target_kl) + " with lines dt 2 lw 2 lc rgb '" + kRed + "' title 'target\\_kl " +
              gnuplot::number(*target_kl) + "'";
    body += "\n";
  }
  body += "unset multiplot\n";
  page.plot({"ppo_metrics", "PPO training metrics", 1200, 700, true, band_data(header, cols), body},
            "PPO expert training against timesteps: action std, explained variance, value loss, entropy loss, "
            "approx KL" +
                std::string(target_kl ? " (dashed: target_kl)" : "") + ", clip fraction.");
}

void bc_loss(Page& page) {
  std::vector<std::map<double, double>> tr, va;
  for (const auto& r : page.runs())
    tr.push_back(series(r, find_stages(r).bc, "train/loss")), va.push_back(series(r, find_stages(r).bc, "val/loss"));
  auto t = aggregate(tr), v = aggregate(va);
  if (t.empty() && v.empty()) return page.missing("bc_loss", "not in this run (no stage logged val/loss)");
  std::string body =
      "set datafile missing 'NaN'\nset grid\nset xlabel 'epoch'\nset ylabel 'MSE loss'\nset key top right\n";
  body += "set title " +
          gnuplot::text("Behavioral cloning loss per epoch" +
                        std::string(page.multi() ? " (mean, 95 % CI over runs)" : "")) +
          "\n";
  std::vector<std::string> el;
  if (!t.empty()) el.push_back(band_elems("bc_loss.dat", 2, kBlue, "train", page.multi()));
  if (!v.empty()) el.push_back(band_elems("bc_loss.dat", 5, kOrange, "validation", page.multi()));
  body += "plot ";
  for (std::size_t i = 0; i < el.size(); ++i) body += (i ? ", " : "") + el[i];
  body += "\n";
  page.plot({"bc_loss", "BC training loss", 800, 500, true,
             band_data("epoch | train/loss mean lo hi | val/loss mean lo hi", {t, v}), body},
            "Behavioral cloning: training and held-out validation loss (MSE to the expert's action) per epoch.");
}

}  // namespace

void training_figures(Page& page) {
  ppo_grid(page);
  bc_loss(page);
}

}  // namespace imitation_report
