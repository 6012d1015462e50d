// The sweep report: trials sorted by the objective, per-setting means with 95 % CIs over seeds, and
// one gnuplot figure per swept parameter (objective of every trial plus the per-value mean and CI),
// drawn with the report's gnuplot driver (il/report/gnuplot.h).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "il/error.h"
#include "il/files.h"
#include "il/registry.h"
#include "il/report.h"
#include "il/report/gnuplot.h"
#include "il/stats.h"
#include "il/sweep/sweep.h"

namespace il {

using nlohmann::json;

namespace {

struct TrialRow {
  int index = 0;
  std::string status, error, run_dir;
  std::map<std::string, std::string> params;
  bool has_obj = false;
  double obj = 0;
  std::map<std::string, double> metrics;  // "stage.figure" -> value
};

std::string num(double v) {
  if (std::isnan(v)) return "nan";
  char b[64];
  std::snprintf(b, sizeof b, "%.6g", v);
  return b;
}

bool as_number(const std::string& s, double& out) {
  if (s.empty()) return false;
  char* end = nullptr;
  out = std::strtod(s.c_str(), &end);
  return end == s.c_str() + s.size() && std::isfinite(out);
}

std::string csv(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

std::string md(const std::string& s) {
  std::string r;
  for (char c : s) {
    if (c == '|')
      r += "\\|";
    else if (c == '\n')
      r += " ";
    else
      r += c;
  }
  return r;
}

std::string safe_name(const std::string& key) {
  std::string s;
  for (char c : key) s += std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' ? c : '_';
  return s;
}

// Mean and 95 % CI of a group; n < 2 gives the mean with the CI collapsed to it.
Summary group_summary(const std::vector<double>& v) {
  Summary s = summarize(v);
  if (s.n < 2) s.ci95_low = s.ci95_high = s.mean;
  return s;
}

}  // namespace

void write_sweep_report(const fs::path& sweep_dir, PluginRegistry* registry) {
  json m = read_manifest(sweep_dir);
  // No objective (none given): every trial runs and is listed, and there is no best setting.
  const std::string objective = m["objective"].is_string() ? m["objective"].get<std::string>() : "";
  bool maximize = m.value("direction", std::string("max")) != "min";
  std::vector<std::string> swept = m.value("swept", std::vector<std::string>{});
  fs::path out = sweep_dir / "report";
  fs::create_directories(out);

  std::vector<TrialRow> rows;
  std::set<std::string> metric_names;
  for (const auto& t : m.value("trials", json::array())) {
    TrialRow r;
    r.index = t.value("index", 0);
    r.status = t.value("status", std::string("pending"));
    r.error = t["error"].is_string() ? t["error"].get<std::string>() : "";
    r.run_dir = t.value("run_dir", "trial_" + std::to_string(r.index));
    r.params = t.value("params", std::map<std::string, std::string>{});
    fs::path summary_file = sweep_dir / r.run_dir / "summary.json";
    if (fs::exists(summary_file)) {
      try {
        json s = json::parse(read_file(summary_file));
        json o = objective.empty() ? json() : objective_value(s, objective);
        if (o.is_number() && r.status == "done") {
          r.has_obj = true;
          r.obj = o.get<double>();
        }
        for (auto st = s["stages"].begin(); st != s["stages"].end(); ++st) {
          if (!st->is_object()) continue;
          for (auto f = st->begin(); f != st->end(); ++f)
            if (f->is_number() && f.key() != "wall_time_s") {
              std::string name = st.key() + "." + f.key();
              r.metrics[name] = f->get<double>();
              metric_names.insert(name);
            }
        }
      } catch (...) {}
    }
    rows.push_back(std::move(r));
  }
  auto better = [&](const TrialRow& a, const TrialRow& b) {
    if (a.has_obj != b.has_obj) return a.has_obj;
    if (a.has_obj && a.obj != b.obj) return maximize ? a.obj > b.obj : a.obj < b.obj;
    return a.index < b.index;
  };
  std::vector<TrialRow> sorted = rows;
  std::stable_sort(sorted.begin(), sorted.end(), better);

  // Settings: trials grouped by every swept value except the seed.
  std::vector<std::string> setting_keys;
  for (const auto& k : swept)
    if (k != "seed") setting_keys.push_back(k);
  struct Setting {
    std::map<std::string, std::string> params;
    std::vector<double> obj;
    std::vector<std::string> seeds;
    std::vector<fs::path> runs;  // the finished trials' run directories
    std::string report;          // its aggregate run report, relative to report/ ("": none)
    int trials = 0, failed = 0;
    Summary s;
  };
  std::map<std::vector<std::string>, Setting> settings;
  std::vector<std::vector<std::string>> order;
  for (const auto& r : rows) {
    std::vector<std::string> key;
    for (const auto& k : setting_keys) key.push_back(r.params.count(k) ? r.params.at(k) : "");
    if (!settings.count(key)) order.push_back(key);
    Setting& s = settings[key];
    for (const auto& k : setting_keys) s.params[k] = r.params.count(k) ? r.params.at(k) : "";
    ++s.trials;
    if (r.status == "done" && entry_exists(sweep_dir / r.run_dir / "summary.json"))
      s.runs.push_back(sweep_dir / r.run_dir);
    if (r.has_obj) {
      s.obj.push_back(r.obj);
      if (r.params.count("seed")) s.seeds.push_back(r.params.at("seed"));
    } else if (r.status == "failed" || r.status == "invalid") {
      ++s.failed;
    }
  }
  std::vector<Setting*> ranked;
  for (const auto& k : order) {
    Setting& s = settings[k];
    if (!s.obj.empty()) s.s = group_summary(s.obj);
    ranked.push_back(&s);
  }
  std::stable_sort(ranked.begin(), ranked.end(), [&](const Setting* a, const Setting* b) {
    if (a->obj.empty() != b->obj.empty()) return !a->obj.empty();
    if (a->obj.empty()) return false;
    return maximize ? a->s.mean > b->s.mean : a->s.mean < b->s.mean;
  });

  // Each setting's aggregate run report over its seeds: what the base spec's own report shows
  // (its evaluations, comparisons and report plugins), with CIs across the trials.
  std::string run_report_notes;
  if (registry) {
    for (std::size_t i = 0; i < order.size(); ++i) {
      Setting& s = settings[order[i]];
      if (s.runs.size() < 2) continue;
      const std::string name = order.size() == 1 ? "seeds" : "setting_" + std::to_string(i);
      ReportOptions ro;
      ro.plugins = registry;
      ro.quiet = true;
      ro.out = out / name;
      try {
        ReportResult res = write_multi_report(s.runs, ro);
        s.report = name + "/report.md";
        for (const auto& n : res.notes) run_report_notes += "- " + name + ": " + md(n) + "\n";
      } catch (const std::exception& e) {
        run_report_notes += "- " + name + ": the aggregate run report failed: " + md(e.what()) + "\n";
      }
    }
  }

  int done = 0, failed = 0, other = 0;
  for (const auto& r : rows)
    (r.status == "done" ? done : (r.status == "failed" || r.status == "invalid") ? failed : other)++;

  // --- report.md
  std::ostringstream o;
  o << "# Sweep " << m.value("id", std::string()) << "\n\n";
  o << "Experiment `" << m.value("experiment", std::string()) << "`, base `" << m["spec"].value("base", std::string())
    << "`";
  auto fixed = m["spec"].value("fixed_overrides", std::vector<std::string>{});
  if (!fixed.empty()) {
    o << ", fixed overrides:";
    for (const auto& f : fixed) o << " `" << f << "`";
  }
  o << ".\n\n";
  o << rows.size() << " trial(s): " << done << " done, " << failed << " failed, " << other << " not finished. ";
  if (objective.empty())
    o << "No objective was given (`objective:` in the sweep file or `objective=` on the command line), so there is "
         "no best setting: each trial's figures are in the trials table.\n\n";
  else
    o << "Objective `" << objective << "` (" << (maximize ? "higher" : "lower") << " is better).\n\n";
  if (!ranked.empty() && !ranked.front()->obj.empty()) {
    const Setting& b = *ranked.front();
    o << "**Best setting:**";
    if (b.params.empty()) o << " (the base spec)";
    for (const auto& [k, v] : b.params) o << " `" << k << "=" << v << "`";
    o << " — mean " << num(b.s.mean) << ", 95 % CI [" << num(b.s.ci95_low) << ", " << num(b.s.ci95_high) << "] over "
      << b.s.n << " seed(s).\n\n";
  }
  bool any_run_report = false;
  for (const Setting* s : ranked) any_run_report |= !s->report.empty();
  if (any_run_report || !run_report_notes.empty()) {
    o << "## Across seeds\n\nEach setting's aggregate report over its finished trials (every stage and "
         "evaluation of the base spec, means with 95 % CIs across seeds, comparisons paired by seed):\n\n";
    for (const Setting* s : ranked) {
      if (s->report.empty()) continue;
      o << "- [";
      if (s->params.empty()) o << "the base spec";
      std::string sep;
      for (const auto& [k, v] : s->params) {
        o << sep << "`" << k << "=" << v << "`";
        sep = " ";
      }
      o << "](" << s->report << ") — " << s->runs.size() << " seeds\n";
    }
    o << "\n" << run_report_notes << (run_report_notes.empty() ? "" : "\n");
  }
  o << "## Settings (mean over seeds, 95 % Student-t CI)\n\n|";
  for (const auto& k : setting_keys) o << " " << md(k) << " |";
  o << " seeds | mean | 95 % CI | std | min | max | failed |\n|";
  for (std::size_t i = 0; i < setting_keys.size() + 7; ++i) o << "---|";
  o << "\n";
  for (const Setting* s : ranked) {
    o << "|";
    for (const auto& k : setting_keys) o << " " << md(s->params.at(k)) << " |";
    if (s->obj.empty())
      o << " 0 | | | | | | " << s->failed << " |\n";
    else
      o << " " << s->s.n << " | " << num(s->s.mean) << " | "
        << (s->s.n > 1 ? "[" + num(s->s.ci95_low) + ", " + num(s->s.ci95_high) + "]" : "(one seed)") << " | "
        << num(s->s.std) << " | " << num(s->s.min) << " | " << num(s->s.max) << " | " << s->failed << " |\n";
  }
  o << "\n## Trials (sorted by the objective)\n\n| trial |";
  for (const auto& k : swept) o << " " << md(k) << " |";
  o << " status | objective |";
  for (const auto& n : metric_names) o << " " << md(n) << " |";
  o << "\n|";
  for (std::size_t i = 0; i < swept.size() + metric_names.size() + 3; ++i) o << "---|";
  o << "\n";
  for (const auto& r : sorted) {
    o << "| [" << r.index << "](../" << r.run_dir << "/summary.json) |";
    for (const auto& k : swept) o << " " << md(r.params.count(k) ? r.params.at(k) : "") << " |";
    o << " " << r.status << " | " << (r.has_obj ? num(r.obj) : "") << " |";
    for (const auto& n : metric_names) o << " " << (r.metrics.count(n) ? num(r.metrics.at(n)) : "") << " |";
    o << "\n";
  }
  bool any_err = false;
  for (const auto& r : rows)
    if (!r.error.empty()) {
      if (!any_err) o << "\n## Failures\n\n";
      any_err = true;
      o << "- trial " << r.index << " (" << r.status << "): " << md(r.error) << "\n";
    }

  // --- per-parameter figures
  std::vector<std::string> plot_keys = objective.empty() ? std::vector<std::string>{} : setting_keys;
  if (!objective.empty() && plot_keys.empty() && std::find(swept.begin(), swept.end(), "seed") != swept.end())
    plot_keys.push_back("seed");
  json figures = json::array();
  std::string gp_notes;
  const std::string exe = gnuplot::find();  // "" : not installed, the scripts are written anyway
  for (const auto& key : plot_keys) {
    std::vector<std::string> values;
    for (const auto& r : rows)
      if (r.params.count(key) && std::find(values.begin(), values.end(), r.params.at(key)) == values.end())
        values.push_back(r.params.at(key));
    bool numeric = !values.empty();
    std::map<std::string, double> xs;
    for (const auto& v : values) {
      double x = 0;
      if (!as_number(v, x)) numeric = false;
      xs[v] = x;
    }
    if (numeric) {
      std::sort(values.begin(), values.end(),
                [&](const std::string& a, const std::string& b) { return xs[a] < xs[b]; });
    } else {
      for (std::size_t i = 0; i < values.size(); ++i) xs[values[i]] = static_cast<double>(i);
    }
    bool logx = false;
    if (numeric && values.size() >= 3) {
      double lo = xs[values.front()], hi = xs[values.back()];
      logx = lo > 0 && hi / lo >= 50;
    }
    std::string base = "objective_vs_" + safe_name(key);
    std::ostringstream dat, pts;
    dat << "# " << key << " (x), mean, ci95_low, ci95_high, n, label: the objective over every trial with this value\n";
    json fig = {{"param", key}, {"png", base + ".png"}, {"svg", base + ".svg"}, {"values", json::array()}};
    bool any = false;
    for (const auto& v : values) {
      std::vector<double> ob;
      for (const auto& r : rows)
        if (r.has_obj && r.params.count(key) && r.params.at(key) == v) {
          ob.push_back(r.obj);
          pts << num(xs[v]) << " " << num(r.obj) << " " << r.index << "\n";
        }
      if (ob.empty()) continue;
      any = true;
      Summary s = group_summary(ob);
      dat << num(xs[v]) << " " << num(s.mean) << " " << num(s.ci95_low) << " " << num(s.ci95_high) << " " << s.n << " "
          << gnuplot::data_string(v) << "\n";
      fig["values"].push_back(
          {{"value", v}, {"n", s.n}, {"mean", s.mean}, {"ci95_low", s.ci95_low}, {"ci95_high", s.ci95_high}});
    }
    write_file_atomic(out / (base + ".dat"), dat.str());
    write_file_atomic(out / (base + "_trials.dat"), "# " + key + " (x), objective, trial\n" + pts.str());
    // The quoting rule of the driver (gnuplot::quote) for every script string; noenhanced text,
    // since parameter and metric names are shown as written.
    using gnuplot::quote;
    std::string body = "set title " + quote("Sweep " + m.value("id", std::string()) + ": " + objective + " vs " + key) +
                       "\nset xlabel " + quote(key) + "\nset ylabel " + quote(objective) +
                       "\nset grid\nset key outside bottom center horizontal\n"
                       "set offsets graph 0.05, graph 0.05, graph 0.05, graph 0.05\n";
    if (logx) body += "set logscale x\n";
    if (!numeric)
      body += "set xrange [-0.5:" + num(static_cast<double>(values.size()) - 0.5) + "]\n";
    else if (values.size() == 1)
      body += "set xrange [" + num(xs[values[0]] - 1) + ":" + num(xs[values[0]] + 1) + "]\n";
    body += "plot " + quote(base + "_trials.dat") +
            " using 1:2 with points pt 7 ps 0.6 lc rgb '#9999cc' title 'trials', \\\n     " + quote(base + ".dat") +
            " using 1:2:3:4 with yerrorbars pt 5 ps 1 lw 1.5 lc rgb '#cc3333' title 'mean, 95% CI', \\\n     " +
            quote(base + ".dat") + " using 1:2" + (numeric ? "" : ":xtic(6)") +
            " with lines lw 1.5 lc rgb '#cc3333' notitle\n";
    gnuplot::Figure f{
        base, "Sweep " + m.value("id", std::string()) + ": " + objective + " vs " + key, 900, 600, false, "", body};
    if (any && !exe.empty()) {
      std::string err = gnuplot::draw(exe, out, f);
      if (!err.empty()) gp_notes += "- " + md(err) + "\n";
    } else {
      gnuplot::write_script(out, f);
      if (!any)
        gp_notes += "- no finished trials yet for the figure of " + key + "\n";
      else
        gp_notes += "- gnuplot is not installed: run `gnuplot " + base + ".gp` in report/ to draw " + base + ".png\n";
    }
    figures.push_back(fig);
  }
  if (!plot_keys.empty()) {
    o << "\n## Figures\n\n";
    for (const auto& f : figures)
      o << "![" << f["param"].get<std::string>() << "](" << f["png"].get<std::string>() << ")\n";
    if (!gp_notes.empty()) o << "\n" << gp_notes;
  }
  write_file_atomic(out / "report.md", o.str());

  // --- CSV + JSON
  std::ostringstream tc;
  tc << "trial";
  for (const auto& k : swept) tc << "," << csv(k);
  tc << ",status,objective";
  for (const auto& n : metric_names) tc << "," << csv(n);
  tc << ",error\n";
  json jtrials = json::array();
  for (const auto& r : sorted) {
    tc << r.index;
    for (const auto& k : swept) tc << "," << csv(r.params.count(k) ? r.params.at(k) : "");
    tc << "," << r.status << "," << (r.has_obj ? num(r.obj) : "");
    for (const auto& n : metric_names) tc << "," << (r.metrics.count(n) ? num(r.metrics.at(n)) : "");
    tc << "," << csv(r.error) << "\n";
    jtrials.push_back({{"index", r.index},
                       {"params", r.params},
                       {"status", r.status},
                       {"objective", r.has_obj ? json(r.obj) : json(nullptr)},
                       {"metrics", r.metrics}});
  }
  write_file_atomic(out / "trials.csv", tc.str());
  std::ostringstream sc;
  for (const auto& k : setting_keys) sc << csv(k) << ",";
  sc << "n,mean,ci95_low,ci95_high,std,min,max,failed\n";
  json jsettings = json::array();
  for (const Setting* s : ranked) {
    for (const auto& k : setting_keys) sc << csv(s->params.at(k)) << ",";
    if (s->obj.empty())
      sc << "0,,,,,,," << s->failed << "\n";
    else
      sc << s->s.n << "," << num(s->s.mean) << "," << num(s->s.ci95_low) << "," << num(s->s.ci95_high) << ","
         << num(s->s.std) << "," << num(s->s.min) << "," << num(s->s.max) << "," << s->failed << "\n";
    json js = {{"params", s->params}, {"n", s->s.n}, {"trials", s->trials}, {"failed", s->failed}, {"seeds", s->seeds}};
    if (!s->report.empty()) js["run_report"] = s->report;
    if (!s->obj.empty())
      js.update({{"mean", s->s.mean},
                 {"ci95_low", s->s.ci95_low},
                 {"ci95_high", s->s.ci95_high},
                 {"std", s->s.std},
                 {"min", s->s.min},
                 {"max", s->s.max}});
    jsettings.push_back(js);
  }
  write_file_atomic(out / "settings.csv", sc.str());
  json rep = {{"sweep", m.value("id", std::string())},
              {"objective", objective},
              {"direction", maximize ? "max" : "min"},
              {"trials", jtrials},
              {"settings", jsettings},
              {"figures", figures},
              {"counts", {{"done", done}, {"failed", failed}, {"other", other}}}};
  write_file_atomic(out / "report.json", rep.dump(2) + "\n");
}

}  // namespace il
