// Reports (il/report.h): loads the runs, makes the generic sections and figures, lets the report
// plugins the spec names (`report_sections:`) or the caller adds (ReportOptions::sections)
// contribute theirs, and writes the page.
#include "il/report.h"

#include <yaml-cpp/yaml.h>

#include <iostream>
#include <memory>

#include "il/error.h"
#include "il/factory.h"
#include "il/report/page.h"
#include "sections.h"

namespace il {

using namespace il::report;

namespace {

struct Loaded {
  std::string name;
  std::shared_ptr<Contributor> contributor;
};

// The report plugins to run: each run's `report_sections: [{plugin: NAME, ...}, ...]`, then
// options.sections, each once (by name, the first entry's parameters).
std::vector<Loaded> load_contributors(const std::vector<RunData>& runs, const ReportOptions& o,
                                      std::vector<std::string>& notes) {
  std::vector<std::pair<std::string, std::string>> wanted;  // name, component YAML
  auto want = [&](const std::string& name, const std::string& yaml) {
    for (const auto& w : wanted)
      if (w.first == name) return;
    wanted.emplace_back(name, yaml);
  };
  for (const auto& r : runs)
    if (r.spec && r.spec["report_sections"] && r.spec["report_sections"].IsSequence())
      for (const auto& c : r.spec["report_sections"])
        if (c.IsMap() && c["plugin"] && c["plugin"].IsScalar()) want(c["plugin"].Scalar(), YAML::Dump(c));
  for (const auto& n : o.sections) want(n, "{plugin: " + n + "}");
  std::vector<Loaded> out;
  for (const auto& [name, yaml] : wanted) {
    if (!o.plugins) {
      notes.push_back("report plugin " + name + ": not loaded (no plugin registry), its sections are missing");
      continue;
    }
    try {
      ComponentSpec spec = o.plugins->parse_component(yaml, PluginKind::Report, "report_sections (" + name + ")");
      out.push_back({name, o.plugins->create_as<Contributor>(spec)});
    } catch (const std::exception& e) {
      notes.push_back("report plugin " + name + ": not loaded, its sections are missing: " + e.what());
      std::cerr << "report: warning: report plugin " << name << " not loaded: " << e.what() << "\n";
    }
  }
  return out;
}

ReportResult make_report(std::vector<RunData> runs, const fs::path& out, const ReportOptions& o) {
  if (o.video_codec != "h264" && o.video_codec != "mp4v")
    throw Error("report: video_codec: expected h264 or mp4v, got '" + o.video_codec + "'");
  std::string gnuplot = gnuplot::find(o.gnuplot);
  if (gnuplot.empty()) throw Error("report: " + gnuplot::not_found_message(o.gnuplot));
  std::vector<std::string> notes;
  auto contributors = load_contributors(runs, o, notes);
  for (auto& r : runs)
    title_roles(r, [&](const std::string& role) {
      for (const auto& c : contributors)
        if (std::string t = c.contributor->role_title(role); !t.empty()) return t;
      return std::string();
    });
  Page page(std::move(runs), out, o, gnuplot);
  for (const auto& n : notes) page.note(n);
  summary_section(page);
  rewards_boxplot(page);
  for (const auto& c : contributors) {
    try {
      c.contributor->contribute(page);
    } catch (const std::exception& e) {
      page.missing(c.name, std::string("the report plugin failed: ") + e.what());
      std::cerr << "report: warning: report plugin " << c.name << " failed: " << e.what() << "\n";
    }
  }
  stage_metrics(page);
  stages_section(page);
  page.write();
  page.say("wrote " + page.result().markdown.string() + " and " + page.result().html.string() + " (" +
           std::to_string(page.result().plots.size()) + " plots)");
  return page.result();
}

}  // namespace

ReportResult write_report(const fs::path& run_dir, const ReportOptions& options) {
  std::vector<RunData> runs;
  runs.push_back(load_run(run_dir));
  return make_report(std::move(runs), run_dir, options);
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
  return make_report(std::move(runs), out, options);
}

}  // namespace il
