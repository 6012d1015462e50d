// A report plugin for the contribution-interface tests (test_report.cpp): titles the role "ref",
// adds a section before the summary with a number from the runs (the first evaluation's mean
// reward), a gnuplot figure of every evaluation's mean, and a note. Its parameter `heading` names
// the section (so a test can see the spec's parameters arrive).
#include <cstdio>

#include "il/plugin.h"
#include "il/report/page.h"

namespace {

class TestSection final : public il::report::Contributor {
 public:
  explicit TestSection(std::string heading) : heading_(std::move(heading)) {}
  std::string role_title(const std::string& role) const override { return role == "ref" ? "Reference" : ""; }
  void contribute(il::report::Page& page) override {
    const auto& evals = page.runs()[0].evals;
    char b[64];
    std::snprintf(b, sizeof b, "%.3f", evals.empty() ? 0.0 : evals[0].mean);
    page.add_section(il::report::Page::Place::Lead, {heading_, std::string("first evaluation mean: ") + b + "\n",
                                                     std::string("<p>first evaluation mean: ") + b + "</p>\n"});
    std::string data = "# index mean\n";
    for (std::size_t i = 0; i < evals.size(); ++i)
      data += std::to_string(i) + " " + il::gnuplot::number(evals[i].mean) + "\n";
    page.plot(
        {"test_figure", "Test figure", 640, 400, true, data, "plot 'test_figure.dat' using 1:2 with points notitle\n"},
        "Every evaluation's mean reward.");
    page.note("test_section was here");
  }

 private:
  std::string heading_;
};

void describe(il::Schema& s) { s.add_string("heading", "Test section", "The section's heading"); }
il::PluginObject* create(const il::Params& p, const il::CreateContext&) {
  return new TestSection(p.get_string("heading"));
}

}  // namespace

IL_PLUGIN(il::PluginKind::Report, "Test report plugin: a section, a figure, a note", nullptr, describe, create, nullptr)
