// Reports: plots (gnuplot scripts + data kept beside the PNG/SVG), tables in Markdown and HTML,
// the side-by-side video; one run or several (means with 95 % CIs across runs).
#include "il/report.h"

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <map>
#include <set>
#include <sstream>

#include "il/error.h"
#include "il/files.h"
#include "il/stats.h"
#include "report_data.h"

namespace il {

using namespace il::report;

namespace {

// ---------------------------------------------------------------- formatting

std::string fmt(const char* f, double v) {
  if (!std::isfinite(v)) return "—";
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}
std::string fmt_opt(const char* f, const std::optional<double>& v) { return v ? fmt(f, *v) : "—"; }
std::string num(double v) {  // data files
  if (!std::isfinite(v)) return "NaN";
  char b[64];
  std::snprintf(b, sizeof b, "%.10g", v);
  return b;
}
std::string pct(const std::optional<double>& v) { return v ? fmt("%.0f %%", *v * 100) : "—"; }
std::string wall_str(const std::optional<double>& s) {
  if (!s) return "—";
  if (*s < 120) return fmt("%.1f s", *s);
  return fmt("%.1f min", *s / 60);
}
std::string labels_str(const std::optional<double>& v) {
  if (!v) return "—";
  return fmt("%.0f", *v);
}
std::string gp_quote(const std::string& s) {  // a gnuplot single-quoted string (file names)
  std::string o = "'";
  for (char c : s) o += c == '\'' ? std::string("''") : std::string(1, c);
  return o + "'";
}
// A title or label: the terminals are `enhanced`, where _ ^ @ & ~ { } are markup (a stage named
// train_expert would print a subscript), so they are escaped.
std::string gp_text(const std::string& s) {
  std::string o;
  for (char c : s) {
    if (std::strchr("_^@&~{}", c) && c) o += '\\';
    o += c;
  }
  return gp_quote(o);
}
std::string html_escape(const std::string& s) {
  std::string o;
  for (char c : s) {
    if (c == '&')
      o += "&amp;";
    else if (c == '<')
      o += "&lt;";
    else if (c == '>')
      o += "&gt;";
    else if (c == '"')
      o += "&quot;";
    else
      o += c;
  }
  return o;
}

// The Provenance list: what run.json (written by every run) says about the code, machine and
// command; empty for a run directory without one. The shared libraries come last, as one item.
std::vector<std::string> provenance_lines(const fs::path& run_dir) {
  const fs::path f = run_dir / "run.json";
  if (!entry_exists(f)) return {};
  json j;
  try {
    j = json::parse(read_file(f));
    if (!j.is_object()) throw Error("not a JSON object");
  } catch (const std::exception& e) {
    return {"run.json unreadable: " + std::string(e.what())};
  }
  auto str = [](const json& v) { return v.is_string() ? v.get<std::string>() : v.is_null() ? "?" : v.dump(); };
  auto at = [&](const char* a, const char* b = nullptr) {
    const json* v = &j;
    for (const char* k : {a, b})
      if (k) v = v->is_object() && v->contains(k) ? &(*v)[k] : nullptr;
    return v ? str(*v) : std::string("?");
  };
  std::vector<std::string> out;
  out.push_back("framework " + at("framework", "version") + ", commit " + at("framework", "git_commit") +
                ", plugin ABI " + at("framework", "plugin_abi"));
  std::string cmd;
  for (const auto& a : j.value("command", json::array())) cmd += (cmd.empty() ? "" : " ") + str(a);
  out.push_back("command: " + cmd + " (in " + at("cwd") + ")");
  std::string threads = "threads: " + at("threads", "used") + " used (spec: " + at("threads", "spec") +
                        ", hardware: " + at("threads", "hardware");
  if (j.contains("threads") && j["threads"].contains("OMP_NUM_THREADS"))
    threads += ", OMP_NUM_THREADS=" + at("threads", "OMP_NUM_THREADS");
  out.push_back("host " + at("host") + ": " + at("cpu", "model") + ", " + at("cpu", "cores") + " cores; " + threads +
                ")");
  std::string time = "started " + at("start_time") + ", ended " + at("end_time") + ": " + at("outcome");
  if (j.contains("exit_status") && !j["exit_status"].is_null()) time += " (exit status " + at("exit_status") + ")";
  if (j.contains("error")) time += ": " + at("error");
  if (j.contains("earlier") && j["earlier"].is_array())
    time += "; resumed, " + std::to_string(j["earlier"].size()) + " earlier invocation(s) in run.json";
  out.push_back(time);
  std::string plugins;
  for (const auto& p : j.value("plugins", json::array()))
    plugins += (plugins.empty() ? "" : ", ") + str(p.value("name", json())) + " (" + str(p.value("file", json())) +
               ", sha256 " + str(p.value("sha256", json())) + ")";
  out.push_back("plugins: " + (plugins.empty() ? std::string("none") : plugins));
  std::vector<std::string> names;
  for (const auto& x : j.value("libraries", json::array())) names.push_back(str(x.value("name", json())));
  std::sort(names.begin(), names.end());
  std::string libs;
  for (const auto& n : names) libs += (libs.empty() ? "" : ", ") + n;
  out.push_back("shared libraries (" + std::to_string(names.size()) + "): " + libs);
  return out;
}
std::string base64(const std::string& in) {
  static const char* t = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((in.size() + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 2 < in.size(); i += 3) {
    uint32_t v = (uint8_t(in[i]) << 16) | (uint8_t(in[i + 1]) << 8) | uint8_t(in[i + 2]);
    for (int k = 3; k >= 0; --k) out += t[(v >> (6 * k)) & 63];
  }
  if (i + 1 == in.size()) {
    uint32_t v = uint8_t(in[i]) << 16;
    out += t[(v >> 18) & 63], out += t[(v >> 12) & 63], out += "==";
  } else if (i + 2 == in.size()) {
    uint32_t v = (uint8_t(in[i]) << 16) | (uint8_t(in[i + 1]) << 8);
    out += t[(v >> 18) & 63], out += t[(v >> 12) & 63], out += t[(v >> 6) & 63], out += '=';
  }
  return out;
}

// ---------------------------------------------------------------- gnuplot

std::string find_gnuplot(const ReportOptions& o) {
  std::string g = o.gnuplot;
  if (g.empty())
    if (const char* e = std::getenv("IL_GNUPLOT")) g = e;
  if (g.empty()) g = "gnuplot";
  auto executable = [](const fs::path& p) { return fs::is_regular_file(p) && ::access(p.c_str(), X_OK) == 0; };
  if (g.find('/') != std::string::npos) {
    if (executable(g)) return g;
  } else if (const char* path = std::getenv("PATH")) {
    std::stringstream ss(path);
    std::string d;
    while (std::getline(ss, d, ':'))
      if (!d.empty() && executable(fs::path(d) / g)) return (fs::path(d) / g).string();
  }
  throw Error("report: gnuplot not found ('" + g +
              "' is not an executable on PATH); install it (Debian: apt-get install gnuplot-nox) or set $IL_GNUPLOT");
}

// Runs `gnuplot NAME.gp` inside dir; returns "" or the error text.
std::string run_gnuplot(const std::string& exe, const fs::path& dir, const std::string& name) {
  fs::path log = dir / (name + ".log");
  pid_t pid = ::fork();
  if (pid < 0) return "fork failed";
  if (pid == 0) {
    if (::chdir(dir.c_str()) != 0) ::_exit(126);
    int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd >= 0) ::dup2(fd, 2), ::dup2(fd, 1), ::close(fd);
    std::string script = name + ".gp";
    ::execl(exe.c_str(), exe.c_str(), script.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {}
  std::string text;
  try {
    text = read_file(log);
  } catch (...) {}
  if (WIFEXITED(status) && WEXITSTATUS(status) == 0 && fs::exists(dir / (name + ".png")) &&
      fs::exists(dir / (name + ".svg"))) {
    std::error_code ec;
    if (text.find_first_not_of(" \n\t") == std::string::npos) fs::remove(log, ec);
    return "";
  }
  if (text.size() > 600) text = text.substr(0, 600) + "...";
  return "gnuplot " + name + ".gp failed (see " + (dir / (name + ".log")).string() + "): " + text;
}

struct Figure {
  std::string name, title, caption;
  bool plotted = false;  // a gnuplot figure (png + svg + gp + dat), else a copied image
};

class Report {
 public:
  Report(std::vector<RunData> runs, fs::path out_dir, const ReportOptions& o)
      : runs_(std::move(runs)), out_(std::move(out_dir)), img_(out_ / "report"), opt_(o) {}
  ReportResult make();

 private:
  bool multi() const { return runs_.size() > 1; }
  void plot(const std::string& name, const std::string& title, const std::string& caption, int w, int h,
            const std::string& data, const std::string& body);
  void missing(const std::string& name, const std::string& why) { res_.missing.push_back(name + ": " + why); }
  void say(const std::string& s) const {
    if (!opt_.quiet) std::cerr << "report: " << s << "\n";
  }

  void ppo_grid();
  void bc_loss();
  void samples();
  void boxplot();
  void dagger_curve();
  void shift();
  void label_budget();
  void video();
  void tables();
  void answer();
  void write_files();

  std::vector<RunData> runs_;
  fs::path out_, img_;
  ReportOptions opt_;
  std::string gnuplot_;
  ReportResult res_;
  std::vector<Figure> figures_;
  std::string answer_md_, answer_html_;
  std::string summary_md_, summary_html_, shift_md_, shift_html_, stages_md_, stages_html_;
  bool have_video_ = false;
  std::string video_note_;  // why the video is not H.264 ("" when it is)
};

void Report::plot(const std::string& name, const std::string& title, const std::string& caption, int w, int h,
                  const std::string& data, const std::string& body) {
  write_file_atomic(img_ / (name + ".dat"), data);
  std::string gp = "# " + title + " — made by `runner report`; re-make with `gnuplot " + name +
                   ".gp` in this folder (data: " + name + ".dat)\n";
  const std::string font = "font 'DejaVu Sans,10'";
  gp += "set terminal pngcairo size " + std::to_string(w) + "," + std::to_string(h) + " enhanced " + font + "\n";
  gp += "set output '" + name + ".png'\n" + body + "set output\n";
  gp += "set terminal svg size " + std::to_string(w) + "," + std::to_string(h) + " enhanced " + font +
        " background '#ffffff'\n";
  gp += "set output '" + name + ".svg'\nreset\n" + body + "set output\n";
  write_file_atomic(img_ / (name + ".gp"), gp);
  std::string err = run_gnuplot(gnuplot_, img_, name);
  if (!err.empty()) {
    missing(name, err);
    return;
  }
  res_.plots.push_back(name);
  figures_.push_back({name, title, caption, true});
}

// ---------------------------------------------------------------- aggregation helpers

struct Band {
  double x = 0, mean = 0, lo = 0, hi = 0;
  int n = 0;
};
// Values y per x from every run, reduced to mean and 95 % CI across runs (n = 1: lo = hi = mean).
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
                                const std::string& xkey = "") {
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

// A band plot element list: "with filledcurves" for the CI when there is one, then the line.
std::string band_elems(const std::string& file, int col, const std::string& color, const std::string& title, bool band,
                       const std::string& style = "linespoints pt 7 ps 0.6") {
  std::string s;
  std::string c = std::to_string(col);
  if (band)
    s += gp_quote(file) + " using 1:" + std::to_string(col + 1) + ":" + std::to_string(col + 2) +
         " with filledcurves fc rgb '" + color + "' fs transparent solid 0.2 noborder title " +
         gp_text(title + " 95 % CI") + ", ";
  s += gp_quote(file) + " using 1:" + c + " with " + style + " lw 2 lc rgb '" + color + "' title " + gp_text(title);
  return s;
}
// Rows "x mean lo hi" of several aligned band lists.
std::string band_data(const std::string& header, const std::vector<std::vector<Band>>& cols) {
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
    d += num(x);
    for (const Band* b : v) d += b ? " " + num(b->mean) + " " + num(b->lo) + " " + num(b->hi) : " NaN NaN NaN";
    d += "\n";
  }
  return d;
}

const char* kBlue = "#1f77b4";
const char* kOrange = "#ff7f0e";
const char* kGreen = "#2ca02c";
const char* kRed = "#d62728";

// ---------------------------------------------------------------- plots

void Report::ppo_grid() {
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
    for (const auto& r : runs_) per.push_back(series(r, r.ppo, p.key));
    cols.push_back(aggregate(per));
    any = any || !cols.back().empty();
  }
  for (const auto& r : runs_)
    if (r.target_kl) target_kl = r.target_kl;
  if (!any) return missing("ppo_metrics", "not in this run (no stage logged train/approx_kl)");
  std::string header = "timesteps";
  for (const auto& p : panels) header += std::string(" | ") + p.key + " mean lo hi";
  std::string body = "set datafile missing 'NaN'\nset autoscale xfixmax\nset multiplot layout 2,3 title " +
                     gp_text(std::string("PPO expert training") + (multi() ? " (mean and 95 % CI over runs)" : "") +
                             " — stage " + runs_[0].ppo) +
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
      xt += (xt.empty() ? "" : ", ") + gp_quote(fmt("%g", v) + unit) + " " + num(x);
    }
    body += "set xtics (" + xt + ")\n";
  }
  for (std::size_t i = 0; i < cols.size(); ++i) {
    body += "set title " + gp_text(panels[i].title) + "\n";
    if (cols[i].empty()) {
      body +=
          "set key off\nset label 1 'not logged' at graph 0.5,0.5 center\nset xrange [0:1]\nset yrange [0:1]\n"
          "plot 2 notitle\nunset label 1\nset autoscale\nset autoscale xfixmax\n";
      continue;
    }
    int col = 2 + static_cast<int>(i) * 3;
    bool kl = std::string(panels[i].key) == "train/approx_kl" && target_kl;
    body += kl ? "set key top right\nset offsets 0, 0, graph 0.3, 0\n" : "set key off\nset offsets 0, 0, 0, 0\n";
    body += "plot " + band_elems("ppo_metrics.dat", col, kBlue, "mean", multi(), "lines");
    if (kl)
      body += ", " + num(*target_kl) + " with lines dt 2 lw 2 lc rgb '" + kRed + "' title 'target\\_kl " +
              num(*target_kl) + "'";
    body += "\n";
  }
  body += "unset multiplot\n";
  plot("ppo_metrics", "PPO training metrics",
       "PPO expert training against timesteps: action std, explained variance, value loss, entropy loss, approx KL" +
           std::string(target_kl ? " (dashed: target_kl)" : "") + ", clip fraction.",
       1200, 700, band_data(header, cols), body);
}

void Report::bc_loss() {
  std::vector<std::map<double, double>> tr, va;
  for (const auto& r : runs_) tr.push_back(series(r, r.bc, "train/loss")), va.push_back(series(r, r.bc, "val/loss"));
  auto t = aggregate(tr), v = aggregate(va);
  if (t.empty() && v.empty()) return missing("bc_loss", "not in this run (no stage logged val/loss)");
  std::string body =
      "set datafile missing 'NaN'\nset grid\nset xlabel 'epoch'\nset ylabel 'MSE loss'\nset key top right\n";
  body += "set title " +
          gp_text("Behavioral cloning loss per epoch" + std::string(multi() ? " (mean, 95 % CI over runs)" : "")) +
          "\n";
  std::vector<std::string> el;
  if (!t.empty()) el.push_back(band_elems("bc_loss.dat", 2, kBlue, "train", multi()));
  if (!v.empty()) el.push_back(band_elems("bc_loss.dat", 5, kOrange, "validation", multi()));
  body += "plot ";
  for (std::size_t i = 0; i < el.size(); ++i) body += (i ? ", " : "") + el[i];
  body += "\n";
  plot("bc_loss", "BC training loss",
       "Behavioral cloning: training and held-out validation loss (MSE to the expert's action) per epoch.", 800, 500,
       band_data("epoch | train/loss mean lo hi | val/loss mean lo hi", {t, v}), body);
}

void Report::samples() {
  for (const auto& r : runs_) {
    if (r.collect.empty()) continue;
    fs::path s = r.dir / r.collect / "samples.png";
    std::error_code ec;
    if (!fs::is_regular_file(s, ec)) continue;  // absent, or a FIFO, a device, a loop: not copied
    fs::copy_file(s, img_ / "samples.png", fs::copy_options::overwrite_existing);
    figures_.push_back({"samples", "Sample expert observations",
                        "Frames of the first demonstration episode (stage " + r.collect + ", from " +
                            (fs::path(r.collect) / "samples.png").string() + ").",
                        false});
    return;
  }
  missing("samples", "not in this run (no stage wrote a samples.png)");
}

void Report::boxplot() {
  std::vector<std::pair<std::string, std::vector<double>>> groups;
  {  // in the runs' evaluation order: the declared roles first (RunData::evals)
    std::map<std::string, std::vector<double>> by_label;
    std::vector<std::string> order;
    for (const auto& r : runs_)
      for (const auto& e : r.evals)
        if (!e.rewards.empty()) {
          std::string l = e.role.empty() ? e.label : e.label.substr(0, e.label.find(" ("));
          if (!by_label.count(l)) order.push_back(l);
          auto& v = by_label[l];
          v.insert(v.end(), e.rewards.begin(), e.rewards.end());
        }
    for (const auto& l : order) groups.emplace_back(l, by_label[l]);
  }
  if (groups.empty()) return missing("rewards_boxplot", "not in this run (no eval.json with per_episode rewards)");
  std::string data = "# episode rewards, one block per policy (gnuplot index i):";
  for (const auto& g : groups) data += " " + g.first;
  data += "\n";
  std::string xt = "set xtics (";
  std::string pl = "plot ";
  const char* colors[] = {kGreen, kRed, kBlue, kOrange, "#9467bd", "#8c564b"};
  for (std::size_t i = 0; i < groups.size(); ++i) {
    if (i) data += "\n\n";
    data += "# " + groups[i].first + " (" + std::to_string(groups[i].second.size()) + " episodes)\n";
    for (double v : groups[i].second) data += num(v) + "\n";
    std::string label = groups[i].first + " (n=" + std::to_string(groups[i].second.size()) + ")";
    xt += (i ? ", " : "") + gp_text(label) + " " + std::to_string(i + 1);
    pl += std::string(i ? ", " : "") + "'rewards_boxplot.dat' index " + std::to_string(i) + " using (" +
          std::to_string(i + 1) + "):1 with boxplot lc rgb '" + colors[i % 6] + "' notitle";
  }
  std::string body =
      "set style boxplot outliers pointtype 7\nset style fill solid 0.35 border -1\nset boxwidth 0.5\n"
      "set grid ytics\nset key off\nset ylabel 'episode reward'\n";
  body += xt + ") scale 0\nset xrange [0.4:" + std::to_string(groups.size()) + ".6]\n";
  body +=
      "set title " + gp_text("Evaluation episode rewards" + std::string(multi() ? " (all runs pooled)" : "")) + "\n";
  body += pl + "\n";
  plot("rewards_boxplot", "Episode rewards",
       "Boxplot of evaluation episode rewards per policy (box: quartiles, whiskers: 1.5 IQR, points: outliers), from "
       "each evaluator's eval.json.",
       800, 500, data, body);
}

void Report::dagger_curve() {
  std::vector<std::map<double, double>> mean, lo, hi, labels;
  for (const auto& r : runs_) {
    mean.push_back(series(r, r.dagger, "eval/mean_reward", "dagger/round"));
    lo.push_back(series(r, r.dagger, "eval/ci95_low", "dagger/round"));
    hi.push_back(series(r, r.dagger, "eval/ci95_high", "dagger/round"));
    labels.push_back(series(r, r.dagger, "dagger/labels", "dagger/round"));
  }
  auto m = aggregate(mean);
  if (m.empty())
    return missing("dagger_curve", "not in this run (no DAgger stage with dagger/round and eval/mean_reward)");
  bool band = multi();
  if (!multi()) {  // one run: the evaluation's own 95 % CI over episodes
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
          gp_text(std::string("DAgger learning curve") +
                  (multi() ? " (mean and 95 % CI over runs)" : " (95 % CI over evaluation episodes)")) +
          "\n";
  std::string base;
  double xmin = m.front().x, xmax = m.back().x;
  body += "set xrange [" + num(xmin - 0.3) + ":" + num(xmax + 0.3) + "]\n";
  int obj = 1;
  double ylo = 1e300, yhi = -1e300;  // the y range holds the curve, its band and the baselines' means
  for (const auto& b : m)
    for (double v : {b.mean, band ? b.lo : b.mean, band ? b.hi : b.mean})
      if (std::isfinite(v)) ylo = std::min(ylo, v), yhi = std::max(yhi, v);
  for (const auto& [role, color, name] : {std::tuple{"expert", kGreen, "expert"}, std::tuple{"bc", kRed, "BC"}}) {
    std::vector<double> means;
    double clo = 0, chi = 0;
    for (const auto& r : runs_)
      if (const auto* e = r.eval(role)) means.push_back(e->mean), clo = e->ci_lo, chi = e->ci_hi;
    if (means.empty()) continue;
    Summary s = summarize(means);
    if (s.n > 1) clo = s.ci95_low, chi = s.ci95_high;
    if (std::isfinite(clo) && std::isfinite(chi))
      body += "set object " + std::to_string(obj++) + " rect from graph 0, first " + num(clo) + " to graph 1, first " +
              num(chi) + " fc rgb '" + color + "' fs transparent solid 0.12 noborder behind\n";
    base += ", " + num(s.mean) + " with lines dt 2 lw 2 lc rgb '" + color + "' title " +
            gp_text(std::string(name) + " " + fmt("%.1f", s.mean));
    ylo = std::min(ylo, s.mean), yhi = std::max(yhi, s.mean);
  }
  if (ylo < yhi) {
    double pad = 0.06 * (yhi - ylo);
    body += "set yrange [" + num(ylo - pad) + ":" + num(yhi + pad) + "]\n";
  }
  body += "plot " + band_elems("dagger_curve.dat", 2, kBlue, "DAgger", band) + base + "\n";
  plot("dagger_curve", "DAgger learning curve",
       "Mean evaluation reward after each DAgger round, with its 95 % CI band; dashed: the expert's and BC's mean "
       "(shaded: their 95 % CI).",
       800, 500, data, body);
}

// Shift records: x = dagger/round when logged, else round 0 (the BC diagnostic) or the DAgger step.
std::map<double, double> shift_series(const RunData& r, const std::string& key) {
  std::map<double, double> m;
  for (const auto& rec : r.metrics) {
    std::optional<double> y, round;
    for (const auto& [k, v] : rec.values) {
      if (k == key) y = v;
      if (k == "dagger/round") round = v;
    }
    if (!y) continue;
    double x = round ? *round : rec.stage == r.dagger ? static_cast<double>(rec.step) : 0.0;
    m[x] = *y;
  }
  return m;
}

void Report::shift() {
  std::vector<std::map<double, double>> ex, le;
  for (const auto& r : runs_)
    ex.push_back(shift_series(r, "shift/expert_states_loss")),
        le.push_back(shift_series(r, "shift/learner_states_loss"));
  auto e = aggregate(ex), l = aggregate(le);
  if (e.empty() && l.empty())
    return missing("shift", "not in this run (no shift/expert_states_loss or shift/learner_states_loss metrics)");
  bool positive = true;
  for (const auto* v : {&e, &l})
    for (const auto& b : *v) positive = positive && b.lo > 0 && b.mean > 0;
  std::string body =
      "set datafile missing 'NaN'\nset grid\nset xlabel 'round (0 = BC)'\nset ylabel 'MSE to the expert''s action'\n"
      "set key top right\nset xtics 1\n";
  double xmin = 1e300, xmax = -1e300;
  for (const auto* v : {&e, &l})
    for (const auto& b : *v) xmin = std::min(xmin, b.x), xmax = std::max(xmax, b.x);
  body += "set xrange [" + num(xmin - 0.3) + ":" + num(xmax + 0.3) + "]\n";
  if (positive) body += "set yrange [0:*]\n";
  body += "set title " +
          gp_text("Distribution shift: imitation loss on expert vs learner states" +
                  std::string(multi() ? " (mean, 95 % CI over runs)" : "")) +
          "\n";
  std::vector<std::string> el;
  if (!e.empty()) el.push_back(band_elems("shift.dat", 2, kGreen, "held-out expert states", multi()));
  if (!l.empty()) el.push_back(band_elems("shift.dat", 5, kRed, "learner's own states", multi()));
  body += "plot ";
  for (std::size_t i = 0; i < el.size(); ++i) body += (i ? ", " : "") + el[i];
  body += "\n";
  plot("shift", "Distribution-shift diagnostic",
       "Imitation loss (MSE to the expert's action) on held-out expert states and on the states the learner itself "
       "visits (labelled by the expert), for BC (round 0) and after each DAgger round. The gap is the distribution "
       "shift.",
       800, 500,
       band_data("round | shift/expert_states_loss mean lo hi | shift/learner_states_loss mean lo hi", {e, l}), body);
}

// Several runs: reward against the number of expert labels, one point per run and method (the
// classic DAgger plot when the runs differ in their label budgets).
void Report::label_budget() {
  if (!multi()) return;
  std::string data = "# one block per method (gnuplot index i): expert labels, mean reward, ci95_low, ci95_high, run\n";
  std::string pl = "plot ";
  int block = 0;
  std::set<double> xs;
  for (const auto& [role, color, name] : {std::tuple{"bc", kRed, "BC"}, std::tuple{"dagger", kBlue, "DAgger"}}) {
    std::string rows;
    for (const auto& r : runs_)
      if (const auto* e = r.eval(role); e && e->labels && *e->labels > 0) {
        rows += num(*e->labels) + " " + num(e->mean) + " " + num(e->ci_lo) + " " + num(e->ci_hi) + " " +
                r.dir.filename().string() + "\n";
        xs.insert(*e->labels);
      }
    if (rows.empty()) continue;
    if (block) data += "\n\n", pl += ", ";
    data += "# " + std::string(name) + "\n" + rows;
    pl += "'label_budget.dat' index " + std::to_string(block) + " using 1:2:3:4 with yerrorbars pt 7 lc rgb '" + color +
          "' title " + gp_text(std::string(name) + " (95 % CI over episodes)");
    ++block;
  }
  if (block == 0 || xs.size() < 2)
    return missing("label_budget", "not in these runs (no BC/DAgger label counts that differ)");
  std::string body =
      "set grid\nset key below horizontal\nset xlabel 'expert labels used'\nset ylabel 'mean evaluation reward'\n"
      "set offsets graph 0.05, graph 0.05, 0, 0\n";
  body += "set title 'Reward against the expert-label budget (one point per run)'\n";
  std::vector<double> expert;
  for (const auto& r : runs_)
    if (const auto* e = r.eval("expert")) expert.push_back(e->mean);
  if (!expert.empty()) {
    double m = summarize(expert).mean;
    pl += ", " + num(m) + " with lines dt 2 lw 2 lc rgb '" + kGreen + "' title 'expert (mean over runs) " +
          fmt("%.1f", m) + "'";
  }
  body += pl + "\n";
  plot("label_budget", "Label budget",
       "Mean evaluation reward of BC and DAgger against the number of expert labels each used, one point per run "
       "(bars: the evaluation's 95 % CI); dashed: the expert's mean over runs.",
       800, 500, data, body);
}

void Report::video() {
  if (!opt_.video) {
    res_.notes.push_back("video: skipped (--no-video)");
    return;
  }
  if (multi()) {
    res_.notes.push_back("video: made per run (runner report RUN_DIR), not for an aggregate");
    return;
  }
  if (!opt_.registry) {
    res_.notes.push_back("video: skipped (no plugin registry to load the policies)");
    return;
  }
  say("video: rendering one evaluation episode per policy");
  VideoOutcome v;
  try {
    v = write_video(runs_[0], opt_, img_ / "video.mp4", img_ / "video_poster.png");
  } catch (const std::exception& e) {
    v.error = e.what();
  }
  const std::string& why = v.error;
  if (why.empty()) {
    have_video_ = true;
    res_.video_codec = v.codec;
    res_.notes.push_back("video: report/video.mp4 (" + std::string(v.codec == "avc1" ? "H.264, " : "") + v.codec + ")");
    if (!v.note.empty()) {
      video_note_ = v.note;
      res_.notes.push_back("video: " + v.note);
    }
    // Unlike progress lines, a missing encoder is worth a warning even when quiet.
    if (v.fallback) std::cerr << "report: warning: " << v.note << "\n";
  } else {
    std::error_code ec;
    fs::remove(img_ / "video.mp4", ec);
    fs::remove(img_ / "video_poster.png", ec);
    res_.notes.push_back("video: not made: " + why);
  }
}

// ---------------------------------------------------------------- tables

struct Row {
  std::vector<std::string> cells;
};
// Columns before `left` are text (left-aligned), the others numbers (right-aligned).
std::string md_table(const std::vector<std::string>& head, const std::vector<Row>& rows, std::size_t left = 1) {
  std::string s = "|";
  for (const auto& h : head) s += " " + h + " |";
  s += "\n|";
  for (std::size_t i = 0; i < head.size(); ++i) s += i >= left ? "---:|" : "---|";
  s += "\n";
  for (const auto& r : rows) {
    s += "|";
    for (const auto& c : r.cells) s += " " + c + " |";
    s += "\n";
  }
  return s;
}
std::string html_table(const std::vector<std::string>& head, const std::vector<Row>& rows, std::size_t left = 1) {
  std::string s = "<table>\n<thead><tr>";
  for (const auto& h : head) s += "<th>" + html_escape(h) + "</th>";
  s += "</tr></thead>\n<tbody>\n";
  for (const auto& r : rows) {
    s += "<tr>";
    for (std::size_t i = 0; i < r.cells.size(); ++i)
      s += (i >= left ? "<td class=\"n\">" : "<td>") + html_escape(r.cells[i]) + "</td>";
    s += "</tr>\n";
  }
  return s + "</tbody>\n</table>\n";
}

std::optional<double> mean_opt(const std::vector<std::optional<double>>& v) {
  double s = 0;
  int n = 0;
  for (const auto& x : v)
    if (x && std::isfinite(*x)) s += *x, ++n;
  if (n == 0) return std::nullopt;
  return s / n;
}

struct ShiftNumbers {
  std::optional<double> expert, learner;
  std::optional<double> round;
};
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

void Report::tables() {
  // Summary table: reward, the env's declared episode metrics, episode length, labels, time.
  const auto cols = metric_columns(runs_);
  std::vector<std::string> head = {"Policy", "Training method", "Mean reward ± std", "95 % CI"};
  for (const auto& c : cols) head.push_back(c.label);
  for (const char* h : {"Episode length", "Expert labels", "Training wall time"}) head.push_back(h);
  std::vector<Row> rows;
  if (!multi()) {
    for (const auto& e : runs_[0].evals) {
      Row row{{e.label, e.method, fmt("%.2f", e.mean) + " ± " + fmt("%.2f", e.std),
               "[" + fmt("%.2f", e.ci_lo) + ", " + fmt("%.2f", e.ci_hi) + "]"}};
      for (const auto& c : cols) row.cells.push_back(metric_str(c, metric_of(e, c.key)));
      for (const auto& x : {fmt_opt("%.1f", e.mean_length), labels_str(e.labels), wall_str(e.wall)})
        row.cells.push_back(x);
      rows.push_back(row);
    }
  } else {
    std::vector<std::string> order;
    std::map<std::string, std::vector<const EvalInfo*>> by;
    for (const auto& r : runs_)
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
      for (const auto& x :
           {fmt_opt("%.1f", mean_opt(lengths)), labels_str(mean_opt(labels)), wall_str(mean_opt(walls))})
        row.cells.push_back(x);
      rows.push_back(row);
    }
  }
  if (rows.empty()) {
    summary_md_ = "_No evaluation stage in " + std::string(multi() ? "these runs" : "this run") + "._\n";
    summary_html_ = "<p><em>" + html_escape(summary_md_.substr(1, summary_md_.size() - 3)) + "</em></p>\n";
  } else {
    std::string note = multi()
                           ? "Across runs: the mean of the runs' mean rewards ± their std, and a Student-t 95 % CI of "
                             "that mean over runs; other columns are means over runs.\n"
                           : "Mean ± std over evaluation episodes; 95 % CI: Student-t interval of the mean.\n";
    summary_md_ = md_table(head, rows, 2) + "\n" + note;
    summary_html_ = html_table(head, rows, 2) + "<p class=\"note\">" + html_escape(note) + "</p>\n";
    std::string csv = "policy,method,mean,std,ci95_low,ci95_high";
    for (const auto& c : cols) csv += "," + c.key;
    csv += ",mean_length,labels,wall_time_s\n";
    auto opt = [](const std::optional<double>& v) { return v ? num(*v) : std::string(); };
    if (!multi()) {
      for (const auto& e : runs_[0].evals) {
        csv +=
            e.label + "," + e.method + "," + num(e.mean) + "," + num(e.std) + "," + num(e.ci_lo) + "," + num(e.ci_hi);
        for (const auto& c : cols) csv += "," + opt(metric_of(e, c.key));
        csv += "," + opt(e.mean_length) + "," + opt(e.labels) + "," + opt(e.wall) + "\n";
      }
      write_file_atomic(img_ / "summary.csv", csv);
    }
  }

  // The tutorial's qualitative table, with measured numbers.
  auto reward_of = [&](const char* role) -> std::optional<double> {
    std::vector<std::optional<double>> v;
    for (const auto& r : runs_)
      if (const auto* e = r.eval(role)) v.push_back(e->mean);
    return mean_opt(v);
  };
  auto measured = [&](bool last) -> std::string {
    std::vector<std::optional<double>> ex, le, ratio, round;
    for (const auto& r : runs_) {
      auto s = shift_at(r, last);
      ex.push_back(s.expert), le.push_back(s.learner), round.push_back(s.round);
      if (s.expert && s.learner && *s.expert > 0) ratio.push_back(*s.learner / *s.expert);
    }
    auto e = mean_opt(ex), l = mean_opt(le), q = mean_opt(ratio);
    if (!e && !l) return "not measured in " + std::string(multi() ? "these runs" : "this run");
    std::string s = (last ? "after round " + fmt("%.0f", mean_opt(round).value_or(0)) + ": " : std::string()) +
                    "learner-state loss " + fmt_opt("%.4g", l) + " vs expert-state loss " + fmt_opt("%.4g", e);
    if (q) s += " (ratio " + fmt("%.2f", *q) + "x)";
    if (multi()) s += ", means over runs";
    return s;
  };
  auto rw = [&](const char* role) {
    auto v = reward_of(role);
    return v ? fmt("%.2f", *v) : std::string("—");
  };
  const std::vector<std::string> qh = {"Method", "Distribution shift (tutorial)", "Measured here", "Mean reward"};
  std::vector<Row> q = {
      {{"BC", "suffers from it: trained on expert states only, its errors compound on states the expert never visits",
        measured(false), rw("bc")}},
      {{"DAgger", "mitigates it: the expert labels the states the learner itself visits, which are aggregated",
        measured(true), rw("dagger")}}};
  shift_md_ = md_table(qh, q, 3) +
              "\nLoss: MSE to the expert's action; ratio > 1 means the learner does worse on its own states "
              "than on the expert's (the shift).\n";
  shift_html_ = html_table(qh, q, 3) +
                "<p class=\"note\">Loss: MSE to the expert's action; ratio &gt; 1 means the learner does "
                "worse on its own states than on the expert's (the shift).</p>\n";

  // Stages.
  const std::vector<std::string> sh = {"Run", "Stage", "Plugin", "Status", "Wall time"};
  std::vector<Row> srows;
  for (const auto& r : runs_)
    for (const auto& s : r.stages) {
      const json& ss = r.summary["stages"].value(s, json::object());
      srows.push_back(
          {{r.dir.filename().string(), s, r.plugin.at(s).empty() ? "—" : r.plugin.at(s),
            ss.is_object() ? ss.value("status", std::string("—")) : "—", wall_str(r.stage_number(s, "wall_time_s"))}});
    }
  stages_md_ = md_table(sh, srows, 4);
  stages_html_ = html_table(sh, srows, 4);
}

// The question of the study in a few sentences, from the same numbers as the tables: is DAgger's
// reward above BC's (Welch 95 % interval of the difference over episodes; over runs, paired by
// run), how far each is from the expert, and the shift ratio before and after DAgger.
void Report::answer() {
  struct Line {
    std::string lead, rest;
  };
  std::vector<Line> lines;
  // Per-episode rewards (one run) or per-run means (several runs) of a role, paired by run.
  auto samples = [&](const char* role) {
    std::vector<double> v;
    if (!multi()) {
      if (const auto* e = runs_[0].eval(role)) v = e->rewards;
    } else {
      for (const auto& r : runs_)
        if (const auto* e = r.eval(role)) v.push_back(e->mean);
    }
    return v;
  };
  auto diff = [&](const char* a, const char* b) -> std::optional<Difference> {
    auto x = samples(a), y = samples(b);
    if (x.empty() || y.empty()) return std::nullopt;
    if (!multi()) {
      // The evaluators ran the same seeds (tracks): pair the episodes by seed.
      const auto *ea = runs_[0].eval(a), *eb = runs_[0].eval(b);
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
    for (const auto& r : runs_)
      if (const auto* ea = r.eval(a), *eb = r.eval(b); ea && eb) d.push_back(ea->mean - eb->mean);
    if (d.empty()) return std::nullopt;
    Summary sd = summarize(d);
    return Difference{sd.mean, sd.ci95_low, sd.ci95_high, double(sd.n - 1)};
  };
  auto ci = [](const Difference& d) {
    return fmt("%+.1f", d.diff) + " (95 % CI [" + fmt("%.1f", d.lo) + ", " + fmt("%.1f", d.hi) + "])";
  };
  auto over = [&](const char* a, const char* b) -> std::string {
    if (multi()) return " over " + std::to_string(runs_.size()) + " runs, paired by run";
    const auto *ea = runs_[0].eval(a), *eb = runs_[0].eval(b);
    return ea && eb && !ea->seeds.empty() && ea->seeds == eb->seeds ? ", paired by evaluation seed"
                                                                    : ", Welch interval over episodes";
  };
  auto mean_of = [&](const char* role) -> std::optional<double> {
    auto v = samples(role);
    if (v.empty()) return std::nullopt;
    return summarize(v).mean;
  };
  auto rel = [&](const Difference& d) {
    auto m = mean_of("expert");
    return m && *m != 0 ? " = " + fmt("%.1f", 100 * std::fabs(d.diff / *m)) + " % of the expert's reward"
                        : std::string();
  };
  if (auto d = diff("dagger", "bc")) {
    if (d->lo > 0)
      lines.push_back({"Yes: DAgger beats BC.", "DAgger - BC reward " + ci(*d) + over("dagger", "bc") + rel(*d) + "."});
    else if (d->hi < 0)
      lines.push_back({"No: BC beats DAgger.", "DAgger - BC reward " + ci(*d) + over("dagger", "bc") + rel(*d) + "."});
    else
      lines.push_back({"No significant difference between DAgger and BC.",
                       "DAgger - BC reward " + ci(*d) + over("dagger", "bc") + rel(*d) + "; the interval contains 0."});
  } else {
    lines.push_back({"Not answered:",
                     std::string("the ") + (multi() ? "runs lack" : "run lacks") + " a BC or a DAgger evaluation."});
  }
  auto ex = diff("bc", "expert"), dx = diff("dagger", "expert");
  auto me = mean_of("expert"), mb = mean_of("bc"), md = mean_of("dagger");
  auto vs_expert = [&](const char* name, const char* role, const std::optional<Difference>& d,
                       const std::optional<double>& m) {
    if (!d || !me || !m) return;
    std::string where = d->hi < 0   ? "below the expert"
                        : d->lo > 0 ? "above the expert"
                                    : "not significantly different from the expert";
    lines.push_back({std::string(name) + " vs expert:", fmt("%.1f", *m) + " against " + fmt("%.1f", *me) + ", " +
                                                            where + " (" + name + " - expert " + ci(*d) +
                                                            over(role, "expert") + ")."});
  };
  vs_expert("BC", "bc", ex, mb);
  vs_expert("DAgger", "dagger", dx, md);
  if (ex && ex->hi < 0 && me && mb && md)
    lines.push_back({"Gap closed:",
                     "DAgger recovers " + fmt("%.0f", 100 * (*md - *mb) / (*me - *mb)) + " % of the expert - BC gap."});
  auto ratio = [&](bool last) -> std::optional<double> {
    std::vector<std::optional<double>> q;
    for (const auto& r : runs_) {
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
  answer_md_.clear();
  answer_html_ = "<ul>\n";
  for (const auto& l : lines) {
    answer_md_ += "- **" + l.lead + "** " + l.rest + "\n";
    answer_html_ += "<li><strong>" + html_escape(l.lead) + "</strong> " + html_escape(l.rest) + "</li>\n";
  }
  answer_html_ += "</ul>\n";
}

// ---------------------------------------------------------------- output

std::string rel_to(const fs::path& p, const fs::path& base) { return fs::relative(p, base).generic_string(); }

void Report::write_files() {
  std::string title =
      multi() ? "Report: " + std::to_string(runs_.size()) + " runs" : "Report: " + runs_[0].dir.filename().string();
  std::string experiment = runs_[0].summary.value("experiment", std::string("?"));
  std::string md = "# " + title + "\n\n";
  std::string html =
      "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>" + html_escape(title) +
      "</title>\n<style>\nbody{font-family:sans-serif;max-width:1250px;margin:2em auto;padding:0 1em;color:#222}\n"
      "table{border-collapse:collapse;margin:1em 0}th,td{border:1px solid #bbb;padding:4px 8px}"
      "th{background:#eee}td.n{text-align:right}\nfigure{margin:1.5em 0}img{max-width:100%;border:1px solid #ddd}"
      "\nfigcaption{font-size:90%;color:#444}.note{font-size:90%;color:#555}\n</style>\n</head>\n<body>\n<h1>" +
      html_escape(title) + "</h1>\n";
  std::string info;
  info += "Experiment: `" + experiment + "`";
  std::string hinfo = "<p>Experiment: <code>" + html_escape(experiment) + "</code>";
  if (multi()) {
    info += "; runs:";
    hinfo += "; runs:";
    for (const auto& r : runs_) {
      info += " `" + r.dir.string() + "`";
      hinfo += " <code>" + html_escape(r.dir.string()) + "</code>";
    }
  } else {
    std::string seed = runs_[0].summary.contains("seed") ? runs_[0].summary["seed"].dump() : "?";
    info += "; seed " + seed + "; run directory `" + runs_[0].dir.string() + "`";
    hinfo += "; seed " + html_escape(seed) + "; run directory <code>" + html_escape(runs_[0].dir.string()) + "</code>";
  }
  md += info +
        ".\nMade by `runner report` from metrics.jsonl, summary.json, state.json, spec.yaml and the stages' files "
        "only.\n\n";
  html += hinfo +
          ".<br>Made by <code>runner report</code> from metrics.jsonl, summary.json, state.json, spec.yaml and the "
          "stages' files only.</p>\n";

  md += "## Did DAgger fix BC's distribution shift?\n\n" + answer_md_ + "\n";
  html += "<h2>Did DAgger fix BC's distribution shift?</h2>\n" + answer_html_;
  md += "## Summary\n\n" + summary_md_ + "\n## Distribution shift\n\n" + shift_md_ + "\n";
  html += "<h2>Summary</h2>\n" + summary_html_ + "<h2>Distribution shift</h2>\n" + shift_html_;

  md += "## Plots\n\n";
  html += "<h2>Plots</h2>\n";
  for (const auto& f : figures_) {
    std::string png = rel_to(img_ / (f.name + ".png"), out_);
    md += "### " + f.title + "\n\n![" + f.title + "](" + png + ")\n\n" + f.caption + "\n";
    std::string b64 = base64(read_file(img_ / (f.name + ".png")));
    html += "<figure id=\"" + f.name + "\">\n<h3>" + html_escape(f.title) + "</h3>\n<img alt=\"" +
            html_escape(f.title) + "\" src=\"data:image/png;base64," + b64 + "\">\n<figcaption>" +
            html_escape(f.caption);
    if (f.plotted) {
      std::string svg = rel_to(img_ / (f.name + ".svg"), out_), gp = rel_to(img_ / (f.name + ".gp"), out_),
                  dat = rel_to(img_ / (f.name + ".dat"), out_);
      md += "Files: [SVG](" + svg + ") · [gnuplot script](" + gp + ") · [data](" + dat + ")\n";
      html += " <a href=\"" + svg + "\">SVG</a> · <a href=\"" + gp + "\">gnuplot script</a> · <a href=\"" + dat +
              "\">data</a>";
    }
    md += "\n";
    html += "</figcaption>\n</figure>\n";
  }
  if (have_video_) {
    std::string v = rel_to(img_ / "video.mp4", out_), p = rel_to(img_ / "video_poster.png", out_);
    md += "### Video\n\n[![expert | BC | DAgger](" + p + ")](" + v +
          ")\n\nOne evaluation episode per policy on the same seed, "
          "side by side, with the step and the cumulative reward (" +
          v + ").\n\n";
    if (!video_note_.empty()) md += "Note: " + video_note_ + ".\n\n";
    // muted + playsinline: allowed to play inline everywhere, also on phones; the poster shows
    // before the first frame loads (and stays when the browser cannot decode the file).
    html +=
        "<figure id=\"video\">\n<h3>Video</h3>\n<video controls muted playsinline preload=\"metadata\" "
        "width=\"100%\" poster=\"" +
        p + "\" src=\"" + v +
        "\"></video>\n<figcaption>One evaluation episode per policy on the same seed, side by side, with the step "
        "and the cumulative reward. <a href=\"" +
        v + "\">MP4</a>";
    if (!video_note_.empty()) html += "<br><span class=\"note\">Note: " + html_escape(video_note_) + ".</span>";
    html += "</figcaption>\n</figure>\n";
  }
  if (!res_.missing.empty()) {
    md += "### Not in this report\n\n";
    html += "<h3>Not in this report</h3>\n<ul>\n";
    for (const auto& m : res_.missing) md += "- " + m + "\n", html += "<li>" + html_escape(m) + "</li>\n";
    md += "\n";
    html += "</ul>\n";
  }
  std::vector<std::string> notes = res_.notes;
  for (const auto& r : runs_)
    for (const auto& n : r.notes) notes.push_back(r.dir.filename().string() + ": " + n);
  if (!notes.empty()) {
    md += "### Notes\n\n";
    html += "<h3>Notes</h3>\n<ul>\n";
    for (const auto& n : notes) md += "- " + n + "\n", html += "<li>" + html_escape(n) + "</li>\n";
    md += "\n";
    html += "</ul>\n";
  }
  bool several = runs_.size() > 1;
  std::string prov_md, prov_html;
  for (const auto& r : runs_) {
    const std::string who = several ? r.dir.filename().string() + ": " : "";
    for (const auto& line : provenance_lines(r.dir))
      prov_md += "- " + who + line + "\n", prov_html += "<li>" + html_escape(who + line) + "</li>\n";
  }
  if (!prov_md.empty()) {
    md += "### Provenance\n\n" + prov_md + "\n";
    html += "<h3>Provenance</h3>\n<ul>\n" + prov_html + "</ul>\n";
  }
  md += "## Stages\n\n" + stages_md_;
  html += "<h2>Stages</h2>\n" + stages_html_ + "</body>\n</html>\n";
  res_.markdown = out_ / "report.md";
  res_.html = out_ / "report.html";
  write_file_atomic(res_.markdown, md);
  write_file_atomic(res_.html, html);
}

ReportResult Report::make() {
  if (opt_.video_codec != "h264" && opt_.video_codec != "mp4v")
    throw Error("report: video_codec: expected h264 or mp4v, got '" + opt_.video_codec + "'");
  gnuplot_ = find_gnuplot(opt_);
  fs::create_directories(img_);
  res_.dir = out_;
  ppo_grid();
  bc_loss();
  samples();
  boxplot();
  dagger_curve();
  shift();
  label_budget();
  video();
  tables();
  answer();
  write_files();
  say("wrote " + res_.markdown.string() + " and " + res_.html.string() + " (" + std::to_string(res_.plots.size()) +
      " plots)");
  return res_;
}

}  // namespace

ReportResult write_report(const fs::path& run_dir, const ReportOptions& options) {
  std::vector<RunData> runs;
  runs.push_back(load_run(run_dir));
  return Report(std::move(runs), run_dir, options).make();
}

fs::path default_aggregate_dir(const std::vector<fs::path>& run_dirs) {
  if (run_dirs.empty()) throw Error("report: no run directory given");
  fs::path common = fs::absolute(run_dirs[0]).lexically_normal().parent_path();
  for (const auto& d : run_dirs) {
    fs::path p = fs::absolute(d).lexically_normal().parent_path();
    while (!common.empty() && fs::relative(p, common).string().rfind("..", 0) == 0) common = common.parent_path();
  }
  for (int n = 1;; ++n) {
    fs::path c = common / ("report-" + std::to_string(n));
    if (!fs::exists(c)) return c;
  }
}

ReportResult write_multi_report(const std::vector<fs::path>& run_dirs, const ReportOptions& options) {
  if (run_dirs.size() == 1) return write_report(run_dirs[0], options);
  std::vector<RunData> runs;
  for (const auto& d : run_dirs) runs.push_back(load_run(d));
  fs::path out = options.out.empty() ? default_aggregate_dir(run_dirs) : options.out;
  fs::create_directories(out);
  return Report(std::move(runs), out, options).make();
}

}  // namespace il
