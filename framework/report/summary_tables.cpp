// The generic tables: the evaluations (Summary, summary.csv) and the stages.
#include <algorithm>
#include <cmath>

#include "il/files.h"
#include "il/report/format.h"
#include "il/report/series.h"
#include "il/report/table.h"
#include "il/stats.h"
#include "sections.h"

namespace il::report {

namespace {

// The episode-metric columns: every metric the runs' envs declare, in the order first seen.
struct MetricColumn {
  std::string key, label;
  bool rate = false;
};
std::vector<MetricColumn> metric_columns(const std::vector<RunData>& runs) {
  std::vector<MetricColumn> cols;
  for (const auto& r : runs)
    for (const auto& e : r.evals)
      for (const auto& m : e.metrics)
        if (std::none_of(cols.begin(), cols.end(), [&](const MetricColumn& c) { return c.key == m.key; }))
          cols.push_back({m.key, m.label, m.rate});
  return cols;
}
std::optional<double> metric_of(const EvalInfo& e, const std::string& key) {
  for (const auto& m : e.metrics)
    if (m.key == key) return m.mean;
  return std::nullopt;
}
// A rate as a percentage; a mean with one decimal (tiles: 291.7), three significant digits below 1.
std::string metric_str(const MetricColumn& c, const std::optional<double>& v) {
  if (c.rate) return pct(v);
  return fmt_opt(v && std::fabs(*v) < 1 ? "%.3g" : "%.1f", v);
}

}  // namespace

void summary_section(Page& page) {
  const auto& runs = page.runs();
  const bool multi = page.multi();
  // Summary table: reward, the env's declared episode metrics, episode length, labels, time.
  const auto cols = metric_columns(runs);
  std::vector<std::string> head = {"Policy", "Training method", "Mean reward ± std", "95 % CI"};
  for (const auto& c : cols) head.push_back(c.label);
  for (const char* h : {"Episode length", "Expert labels", "Training wall time"}) head.push_back(h);
  std::vector<Row> rows;
  if (!multi) {
    for (const auto& e : runs[0].evals) {
      Row row{{e.label, e.method, fmt("%.2f", e.mean) + " ± " + fmt("%.2f", e.std),
               "[" + fmt("%.2f", e.ci_lo) + ", " + fmt("%.2f", e.ci_hi) + "]"}};
      for (const auto& c : cols) row.cells.push_back(metric_str(c, metric_of(e, c.key)));
      for (const auto& x : {fmt_opt("%.1f", e.mean_length), count_str(e.labels), wall_str(e.wall)})
        row.cells.push_back(x);
      rows.push_back(row);
    }
  } else {
    std::vector<std::string> order;
    std::map<std::string, std::vector<const EvalInfo*>> by;
    for (const auto& r : runs)
      for (const auto& e : r.evals) {
        if (!by.count(e.label)) order.push_back(e.label);
        by[e.label].push_back(&e);
      }
    for (const auto& l : order) {
      const auto& es = by[l];
      std::vector<double> means;
      std::vector<std::optional<double>> lengths, labels, walls;
      for (const auto* e : es) {
        means.push_back(e->mean), lengths.push_back(e->mean_length);
        labels.push_back(e->labels), walls.push_back(e->wall);
      }
      Summary s = summarize(means);
      std::string ci = s.n > 1 ? "[" + fmt("%.2f", s.ci95_low) + ", " + fmt("%.2f", s.ci95_high) + "]" : "—";
      Row row{{l + " (" + std::to_string(s.n) + " run" + (s.n > 1 ? "s" : "") + ")", es[0]->method,
               fmt("%.2f", s.mean) + " ± " + fmt("%.2f", s.std), ci}};
      for (const auto& c : cols) {
        std::vector<std::optional<double>> v;
        for (const auto* e : es) v.push_back(metric_of(*e, c.key));
        row.cells.push_back(metric_str(c, mean_opt(v)));
      }
      for (const auto& x : {fmt_opt("%.1f", mean_opt(lengths)), count_str(mean_opt(labels)), wall_str(mean_opt(walls))})
        row.cells.push_back(x);
      rows.push_back(row);
    }
  }
  if (rows.empty()) {
    const std::string none = "No evaluation stage in " + std::string(multi ? "these runs" : "this run") + ".";
    page.add_section(Page::Place::Body, {"Summary", "_" + none + "_\n", "<p><em>" + html_escape(none) + "</em></p>\n"});
  } else {
    std::string note = multi
                           ? "Across runs: the mean of the runs' mean rewards ± their std, and a Student-t 95 % CI of "
                             "that mean over runs; other columns are means over runs.\n"
                           : "Mean ± std over evaluation episodes; 95 % CI: Student-t interval of the mean.\n";
    page.add_section(Page::Place::Body,
                     {"Summary", md_table(head, rows, 2) + "\n" + note,
                      html_table(head, rows, 2) + "<p class=\"note\">" + html_escape(note) + "</p>\n"});
    std::string csv = "policy,method,mean,std,ci95_low,ci95_high";
    for (const auto& c : cols) csv += "," + c.key;
    csv += ",mean_length,labels,wall_time_s\n";
    auto opt = [](const std::optional<double>& v) { return v ? gnuplot::number(*v) : std::string(); };
    if (!multi) {
      for (const auto& e : runs[0].evals) {
        csv += e.label + "," + e.method + "," + gnuplot::number(e.mean) + "," + gnuplot::number(e.std) + "," +
               gnuplot::number(e.ci_lo) + "," + gnuplot::number(e.ci_hi);
        for (const auto& c : cols) csv += "," + opt(metric_of(e, c.key));
        csv += "," + opt(e.mean_length) + "," + opt(e.labels) + "," + opt(e.wall) + "\n";
      }
      write_file_atomic(page.files_dir() / "summary.csv", csv);
    }
  }
}

void stages_section(Page& page) {
  const std::vector<std::string> sh = {"Run", "Stage", "Plugin", "Status", "Wall time"};
  std::vector<Row> srows;
  for (const auto& r : page.runs())
    for (const auto& s : r.stages) {
      const json& ss = r.summary["stages"].value(s, json::object());
      srows.push_back(
          {{r.dir.filename().string(), s, r.plugin.at(s).empty() ? "—" : r.plugin.at(s),
            ss.is_object() ? ss.value("status", std::string("—")) : "—", wall_str(r.stage_number(s, "wall_time_s"))}});
    }
  page.add_section(Page::Place::Tail, {"Stages", md_table(sh, srows, 4), html_table(sh, srows, 4)});
}

}  // namespace il::report
