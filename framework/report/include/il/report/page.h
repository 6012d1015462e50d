// A report page and the contribution interface of report plugins.
//
// The framework's report (il/report.h) is generic: for any run it shows the evaluations (a table
// with 95 % CIs, a reward boxplot), each stage's metric curves, the stages and the provenance.
// A study adds its own sections and figures with a report plugin: a plugin of kind Report whose
// object is a report::Contributor, named in the spec (`report_sections: [{plugin: NAME}]`) or by
// `runner report --sections NAME`. Its contribute() gets the Page: the runs (RunData: stages,
// metrics, summaries, evaluations with their declared roles) and calls to add sections (Markdown
// with the same as HTML), gnuplot figures, images, a video, "not in this report" entries and notes.
// docs/report.md has the layout and an example.
#pragma once
#include <filesystem>
#include <string>
#include <vector>

#include "il/plugin.h"
#include "il/report.h"
#include "il/report/gnuplot.h"
#include "il/report/run_data.h"

namespace il::report {

// A block of prose or tables: Markdown and the same in HTML.
struct Section {
  std::string title;  // its h2 heading
  std::string markdown, html;
};

class Page {
 public:
  Page(std::vector<RunData> runs, fs::path dir, const ReportOptions& options, std::string gnuplot);

  const std::vector<RunData>& runs() const { return runs_; }
  bool multi() const { return runs_.size() > 1; }  // an aggregate over several runs
  const ReportOptions& options() const { return options_; }
  const fs::path& dir() const { return dir_; }              // report.md and report.html
  const fs::path& files_dir() const { return files_dir_; }  // dir()/report: figures, data, images

  // Where a section goes: Lead before the summary table (e.g. a study's answer), Body after it,
  // Tail after the figures and notes (the stages table).
  enum class Place { Lead, Body, Tail };
  void add_section(Place where, Section s);
  // Draws a gnuplot figure in files_dir() and shows it under the heading `group`; when gnuplot
  // fails the figure is listed as not in this report and false is returned.
  bool plot(const gnuplot::Figure& figure, const std::string& caption, const std::string& group = "Plots");
  // files_dir()/NAME.png, made by the caller (e.g. copied from a stage), shown under Plots.
  void add_image(const std::string& name, const std::string& title, const std::string& caption);
  // files_dir()/NAME.mp4 with its poster NAME_poster.png, played inline in report.html.
  void add_video(const std::string& name, const std::string& title, const std::string& caption,
                 const std::string& note = "");
  void missing(const std::string& name, const std::string& why);  // "not in this report: NAME: why"
  void note(const std::string& text);
  void say(const std::string& text) const;  // a progress line on stderr unless options().quiet

  ReportResult& result() { return result_; }
  // report.md and report.html.
  void write();

 private:
  struct Figure {
    enum Kind { Plot, Image, Video } kind = Plot;
    std::string name, title, caption, note, group;
  };
  std::vector<RunData> runs_;
  fs::path dir_, files_dir_;
  ReportOptions options_;
  std::string gnuplot_;
  std::vector<Section> lead_, body_, tail_;
  std::vector<Figure> figures_;
  ReportResult result_;
};

// The object a report plugin (PluginKind::Report) creates.
class Contributor : public PluginObject {
 public:
  // The title of a declared role in tables and figures (e.g. "bc" -> "BC"); "" : as written.
  virtual std::string role_title(const std::string& role) const;
  // Adds the plugin's sections and figures; the page's runs already carry the role titles.
  virtual void contribute(Page& page) = 0;
};

}  // namespace il::report
