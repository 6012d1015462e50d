// Reports on the committed fixture runs: every file produced, the Markdown table equals the
// fixture's numbers, valid PNG (IHDR size) and SVG, the HTML refers only to existing files,
// missing/malformed inputs are clear errors, the CLI (the video: test_video.cpp).
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>

#include "il/error.h"
#include "il/files.h"
#include "il/registry.h"
#include "il/report.h"
#include "il/spec.h"
#include "il_test/support.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

const fs::path kFixtures = IL_REPORT_FIXTURES;

class Report : public ::testing::Test {
 protected:
  // A writable copy of a fixture run.
  fs::path copy(const std::string& run) {
    fs::path d = tmp_ / run;
    fs::copy(kFixtures / run, d, fs::copy_options::recursive);
    return d;
  }
  // The fixtures' specs name the report plugin imitation_report: the registry loads it.
  il::ReportOptions quiet() {
    il::ReportOptions o;
    o.video = false;
    o.quiet = true;
    o.plugins = &reg_;
    return o;
  }
  il::PluginRegistry reg_{
      il::PluginRegistry::default_search_path({il::test::plugin_dir(), fs::path(IL_TEST_SECTION_PLUGIN_DIR)})};
  il::test::TempDir tmp_dir_{"il_report_test"};
  const fs::path tmp_ = tmp_dir_.path;
};

std::pair<uint32_t, uint32_t> png_size(const fs::path& p) {
  std::string s = il::read_file(p);
  if (s.size() < 24 || s.compare(0, 8, "\x89PNG\r\n\x1a\n") != 0 || s.compare(12, 4, "IHDR") != 0) return {0, 0};
  auto be = [&](int o) {
    return (uint32_t(uint8_t(s[o])) << 24) | (uint32_t(uint8_t(s[o + 1])) << 16) | (uint32_t(uint8_t(s[o + 2])) << 8) |
           uint32_t(uint8_t(s[o + 3]));
  };
  return {be(16), be(20)};
}

std::string f2(double v) {
  char b[64];
  std::snprintf(b, sizeof b, "%.2f", v);
  return b;
}

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const il::Error& e) {
    return e.what();
  } catch (const std::exception& e) {
    return std::string("NOT il::Error: ") + e.what();
  }
  return "";
}

// Exit status of `cmd`; its output (both streams) in *err.
int run(const std::string& cmd, std::string* err) {
  auto r = il::test::run_command(cmd);
  if (err) *err = r.output;
  return r.status;
}

// The per-episode rewards of a run's evaluation stage (its eval.json).
std::vector<double> eval_rewards(const fs::path& run_dir, const char* stage) {
  std::vector<double> v;
  const json j = json::parse(il::read_file(run_dir / stage / "eval.json"));
  for (const auto& e : j["per_episode"]) v.push_back(e["reward"]);
  return v;
}

double mean(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return s / static_cast<double>(v.size());
}

std::string fmt1(double v, const char* f) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return std::string(buf);
}

const char* kPlots[] = {"ppo_metrics", "bc_loss", "rewards_boxplot", "dagger_curve", "shift"};

void check_plot_files(const fs::path& img) {
  for (const char* p : kPlots) {
    for (const char* ext : {".png", ".svg", ".gp", ".dat"})
      EXPECT_TRUE(fs::is_regular_file(img / (std::string(p) + ext))) << img / (std::string(p) + ext);
    auto [w, h] = png_size(img / (std::string(p) + ".png"));
    const bool grid = std::string(p) == "ppo_metrics";
    EXPECT_EQ(w, grid ? 1200u : 800u) << p;
    EXPECT_EQ(h, grid ? 700u : 500u) << p;
    std::string svg = il::read_file(img / (std::string(p) + ".svg"));
    EXPECT_NE(svg.find("<svg"), std::string::npos) << p;
    EXPECT_NE(svg.find("</svg>"), std::string::npos) << p;
    EXPECT_NE(svg.find(std::string("width=\"") + (std::string(p) == "ppo_metrics" ? "1200" : "800")), std::string::npos)
        << p;
    EXPECT_NE(il::read_file(img / (std::string(p) + ".gp")).find(std::string(p) + ".dat"), std::string::npos) << p;
  }
}

// Every src= / href= of the HTML that is not a data: URI or an anchor names an existing file.
void check_html_refs(const fs::path& html) {
  std::string s = il::read_file(html);
  int n = 0;
  std::vector<std::string> refs;  // (std::regex overflows its stack on the base64 images)
  for (const std::string attr : {" src=\"", " href=\"", " poster=\""})
    for (auto p = s.find(attr); p != std::string::npos; p = s.find(attr, p + 1)) {
      auto b = p + attr.size();
      refs.push_back(s.substr(b, s.find('"', b) - b));
    }
  for (const auto& t : refs) {
    if (t.rfind("data:", 0) == 0 || t.rfind("#", 0) == 0) continue;
    ++n;
    EXPECT_TRUE(fs::is_regular_file(html.parent_path() / t)) << "report.html refers to missing " << t;
  }
  EXPECT_GT(n, 0);
  EXPECT_NE(s.find("data:image/png;base64,iVBORw0KGgo"), std::string::npos);  // embedded PNGs
}

}  // namespace

TEST_F(Report, FixtureRunProducesEveryFile) {
  fs::path d = copy("run_a");
  auto r = il::write_report(d, quiet());
  EXPECT_EQ(r.markdown, d / "report.md");
  EXPECT_TRUE(fs::is_regular_file(d / "report.md"));
  EXPECT_TRUE(fs::is_regular_file(d / "report.html"));
  EXPECT_TRUE(fs::is_regular_file(d / "report" / "summary.csv"));
  EXPECT_TRUE(r.missing.empty()) << r.missing.front();
  // The study's plots, then the generic stage-metric figures of the stages that logged curves.
  EXPECT_EQ(r.plots, (std::vector<std::string>{"rewards_boxplot", "ppo_metrics", "bc_loss", "dagger_curve", "shift",
                                               "stage_expert", "stage_bc", "stage_dagger"}));
  check_plot_files(d / "report");
  auto [w, h] = png_size(d / "report" / "samples.png");
  EXPECT_EQ(w, 96u);
  EXPECT_EQ(h, 24u);
  check_html_refs(d / "report.html");
  std::string md = il::read_file(d / "report.md");
  for (const char* p : kPlots) EXPECT_NE(md.find(std::string("](report/") + p + ".png)"), std::string::npos) << p;
  EXPECT_NE(md.find("](report/samples.png)"), std::string::npos);
  EXPECT_NE(md.find("video: skipped"), std::string::npos);
  // target_kl of the spec is drawn in the PPO grid.
  EXPECT_NE(il::read_file(d / "report" / "ppo_metrics.gp").find("target\\_kl 0.03"), std::string::npos);
}

// Stage names go into plot titles; gnuplot's enhanced text would make "_e" a subscript.
TEST_F(Report, UnderscoresInTitlesAreEscaped) {
  fs::path d = copy("run_a");
  auto rename = [&](const fs::path& f, const std::vector<std::pair<std::string, std::string>>& subs) {
    std::string s = il::read_file(f);
    for (const auto& [from, to] : subs)
      for (size_t at = s.find(from); at != std::string::npos; at = s.find(from, at + to.size()))
        s.replace(at, from.size(), to);
    il::write_file_atomic(f, s);
  };
  rename(d / "spec.yaml",
         {{"[expert,", "[train_expert,"}, {"\nexpert:", "\ntrain_expert:"}, {"@expert/", "@train_expert/"}});
  for (const char* f : {"metrics.jsonl", "summary.json", "state.json"})
    rename(d / f, {{"\"expert\"", "\"train_expert\""}, {"\"expert/", "\"train_expert/"}});
  auto r = il::write_report(d, quiet());
  ASSERT_NE(std::find(r.plots.begin(), r.plots.end(), "ppo_metrics"), r.plots.end());
  const std::string gp = il::read_file(d / "report" / "ppo_metrics.gp");
  EXPECT_NE(gp.find("stage train\\_expert'"), std::string::npos) << gp.substr(0, 400);
  // File names stay literal.
  EXPECT_NE(gp.find("'ppo_metrics.png'"), std::string::npos);
}

TEST_F(Report, MarkdownTableHasTheFixtureNumbers) {
  fs::path d = copy("run_a");
  il::write_report(d, quiet());
  std::string md = il::read_file(d / "report.md");
  json s = json::parse(il::read_file(kFixtures / "run_a" / "summary.json"))["stages"];
  std::istringstream lines(md);
  std::map<std::string, std::string> row;
  for (std::string l; std::getline(lines, l);)
    for (const char* p : {"| Expert", "| BC", "| DAgger"})
      if (l.rfind(p, 0) == 0 && !row.count(p)) row[p] = l;
  const std::vector<std::tuple<std::string, std::string, std::string, std::string>> want = {
      {"| Expert", "eval_expert", "ppo", "expert"},
      {"| BC", "eval_bc", "bc", "bc"},
      {"| DAgger", "eval_dagger", "dagger", "dagger"}};
  for (const auto& [prefix, stage, method, train] : want) {
    ASSERT_TRUE(row.count(prefix)) << prefix << "\n" << md;
    const std::string& l = row[prefix];
    const json& e = s[stage];
    EXPECT_NE(l.find("| " + method + " |"), std::string::npos) << l;
    EXPECT_NE(l.find("| " + f2(e["mean_reward"]) + " ± " + f2(e["std_reward"]) + " |"), std::string::npos) << l;
    EXPECT_NE(l.find("| [" + f2(e["ci95_low"]) + ", " + f2(e["ci95_high"]) + "] |"), std::string::npos) << l;
    // The env's declared metrics (tiles visited, lap completion), then the episode length.
    char b[96];
    const json& m = e["episode_metrics"];
    ASSERT_EQ(m.size(), 2u);
    std::snprintf(b, sizeof b, "| %.1f | %.0f %% | %.1f |", m[0]["mean"].get<double>(),
                  100 * m[1]["mean"].get<double>(), e["mean_length"].get<double>());
    EXPECT_NE(l.find(b), std::string::npos) << l << " wants " << b;
    double wall = s[train]["wall_time_s"];
    std::snprintf(b, sizeof b, wall < 120 ? "%.1f s |" : "%.1f min |", wall < 120 ? wall : wall / 60);
    EXPECT_NE(l.find(b), std::string::npos) << l << " wants " << b;
  }
  EXPECT_NE(md.find("| Policy | Training method | Mean reward ± std | 95 % CI | Tiles visited | Lap completion | "
                    "Episode length | Expert labels | Training wall time |"),
            std::string::npos)
      << md;
  // Expert labels: BC = the demonstrations' transitions, DAgger = its aggregated labels, the PPO
  // expert none.
  EXPECT_NE(row["| Expert"].find("| 0 |"), std::string::npos) << row["| Expert"];
  EXPECT_NE(row["| BC"].find("| " + std::to_string(s["collect"]["transitions"].get<int64_t>()) + " |"),
            std::string::npos);
  EXPECT_NE(row["| DAgger"].find("| " + std::to_string(s["dagger"]["labels"].get<int64_t>()) + " |"),
            std::string::npos);
  // The shift table: BC's learner-state vs expert-state loss from the shift_bc record.
  EXPECT_NE(md.find("learner-state loss"), std::string::npos);
  EXPECT_NE(md.find("after round 5"), std::string::npos);
  // The HTML carries the same table.
  std::string html = il::read_file(d / "report.html");
  EXPECT_NE(html.find("<td class=\"n\">" + f2(s["eval_bc"]["mean_reward"]) + " ± " + f2(s["eval_bc"]["std_reward"]) +
                      "</td>"),
            std::string::npos);
}

// Roles come from the spec's `compare:` only: without it every evaluation is shown under its
// stage name, with its numbers, and the comparison is not answered (no role is guessed).
TEST_F(Report, EvaluationsWithoutDeclaredRolesKeepTheirStageNames) {
  fs::path d = copy("run_a");
  std::string spec = il::read_file(d / "spec.yaml"), kept;
  std::istringstream in(spec);
  for (std::string l; std::getline(in, l);)
    if (l.rfind("compare:", 0) != 0) kept += l + "\n";
  ASSERT_NE(kept, spec);
  il::write_file_atomic(d / "spec.yaml", kept);
  il::write_report(d, quiet());
  std::string md = il::read_file(d / "report.md");
  json s = json::parse(il::read_file(d / "summary.json"))["stages"];
  // Each row: the stage name and the plugin that trained the policy.
  for (const auto& [stage, trainer] : std::vector<std::pair<std::string, std::string>>{
           {"eval_expert", "ppo"}, {"eval_bc", "bc"}, {"eval_dagger", "dagger"}})
    EXPECT_NE(md.find("| " + stage + " | " + trainer + " | " + f2(s[stage]["mean_reward"])), std::string::npos)
        << stage << "\n"
        << md;
  EXPECT_EQ(md.find("\n| Expert"), std::string::npos) << md;  // no row titled by a role
  EXPECT_NE(md.find("**Not answered:**"), std::string::npos) << md;
  // Declared under other names, the same stages take those roles' places in the table.
  il::write_file_atomic(d / "spec.yaml", kept + "compare: {expert: eval_dagger}\n");
  il::write_report(d, quiet());
  md = il::read_file(d / "report.md");
  EXPECT_NE(md.find("| Expert (cnn) | dagger | " + f2(s["eval_dagger"]["mean_reward"])), std::string::npos) << md;
}

TEST_F(Report, AbsentDataIsListedNotFatal) {
  fs::path d = copy("run_b");  // no samples.png
  // Drop the DAgger and shift records too: those plots must be listed as absent.
  std::string m = il::read_file(d / "metrics.jsonl"), kept;
  std::istringstream in(m);
  for (std::string l; std::getline(in, l);)
    if (l.find("\"stage\":\"dagger\"") == std::string::npos && l.find("shift/") == std::string::npos) kept += l + "\n";
  il::write_file_atomic(d / "metrics.jsonl", kept);
  auto r = il::write_report(d, quiet());
  std::set<std::string> miss;
  for (const auto& x : r.missing) miss.insert(x.substr(0, x.find(':')));
  EXPECT_EQ(miss, (std::set<std::string>{"samples", "dagger_curve", "shift"}));
  std::string md = il::read_file(d / "report.md");
  EXPECT_NE(md.find("### Not in this report"), std::string::npos);
  EXPECT_NE(md.find("dagger_curve: not in this run"), std::string::npos);
  EXPECT_NE(md.find("not measured in this run"), std::string::npos);
  EXPECT_FALSE(fs::exists(d / "report" / "dagger_curve.png"));
  check_html_refs(d / "report.html");
  // No target_kl in run_b's spec: no target line.
  EXPECT_EQ(il::read_file(d / "report" / "ppo_metrics.gp").find("target"), std::string::npos);
}

// The answer section: DAgger - BC paired by evaluation seed (one run) or by run (several), from
// the fixture's eval.json files.
TEST_F(Report, AnswerStatesTheVerdictWithTheFixtureNumbers) {
  fs::path a = copy("run_a");
  il::write_report(a, quiet());
  std::string md = il::read_file(a / "report.md");
  const double e = mean(eval_rewards(a, "eval_expert")), bc = mean(eval_rewards(a, "eval_bc")),
               dg = mean(eval_rewards(a, "eval_dagger"));
  EXPECT_NE(md.find("## Did DAgger fix BC's distribution shift?"), std::string::npos);
  EXPECT_NE(md.find("- **Yes: DAgger beats BC.** DAgger - BC reward " + fmt1(dg - bc, "%+.1f") + " (95 % CI ["),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("paired by evaluation seed"), std::string::npos);
  EXPECT_NE(md.find("DAgger recovers " + fmt1(100 * (dg - bc) / (e - bc), "%.0f") + " % of the expert - BC gap"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("**Distribution shift:** BC's imitation loss"), std::string::npos);
}

TEST_F(Report, AnswerOfSeveralRunsPairsTheDifferenceByRun) {
  fs::path a = copy("run_a"), b = copy("run_b");
  const double bc = mean(eval_rewards(a, "eval_bc")), dg = mean(eval_rewards(a, "eval_dagger"));
  auto o = quiet();
  o.out = tmp_ / "agg";
  il::write_multi_report({a, b}, o);
  std::string md = il::read_file(tmp_ / "agg" / "report.md");
  const double d2 = mean(eval_rewards(b, "eval_dagger")) - mean(eval_rewards(b, "eval_bc"));
  EXPECT_NE(md.find("DAgger - BC reward " + fmt1(((dg - bc) + d2) / 2, "%+.1f") + " (95 % CI ["), std::string::npos)
      << md;
  EXPECT_NE(md.find("over 2 runs, paired by run"), std::string::npos);
}

TEST_F(Report, DefaultAggregateDirIsANumberedReportDirBesideTheRuns) {
  fs::path a = copy("run_a"), b = copy("run_b");
  EXPECT_EQ(il::default_aggregate_dir({a, b}), tmp_ / "report-1");
}

TEST_F(Report, SeveralRunsAggregateWithCIs) {
  fs::path a = copy("run_a"), b = copy("run_b");
  auto o = quiet();
  o.out = tmp_ / "agg";
  auto r = il::write_multi_report({a, b}, o);
  EXPECT_EQ(r.dir, tmp_ / "agg");
  check_plot_files(tmp_ / "agg" / "report");
  check_html_refs(tmp_ / "agg" / "report.html");
  std::string md = il::read_file(tmp_ / "agg" / "report.md");
  json sa = json::parse(il::read_file(a / "summary.json"))["stages"],
       sb = json::parse(il::read_file(b / "summary.json"))["stages"];
  double ma = sa["eval_dagger"]["mean_reward"], mb = sb["eval_dagger"]["mean_reward"];
  EXPECT_NE(md.find("(2 runs) | dagger | " + f2((ma + mb) / 2) + " ± " + f2(std::abs(ma - mb) / 2) + " |"),
            std::string::npos)
      << md;
  // The curve's data: per round, the mean over runs and a CI that contains it.
  std::ifstream dat(tmp_ / "agg" / "report" / "dagger_curve.dat");
  std::string line;
  int rows = 0;
  while (std::getline(dat, line)) {
    if (line.empty() || line[0] == '#') continue;
    double x, m, lo, hi;
    ASSERT_EQ(std::sscanf(line.c_str(), "%lf %lf %lf %lf", &x, &m, &lo, &hi), 4) << line;
    EXPECT_LT(lo, m);
    EXPECT_GT(hi, m);
    ++rows;
  }
  EXPECT_EQ(rows, 5);
  EXPECT_NE(il::read_file(tmp_ / "agg" / "report" / "rewards_boxplot.gp").find("n=100"), std::string::npos);
  // The label-budget plot: one point per run and method.
  EXPECT_EQ(png_size(tmp_ / "agg" / "report" / "label_budget.png"), (std::pair<uint32_t, uint32_t>{800, 500}));
  EXPECT_NE(il::read_file(tmp_ / "agg" / "report" / "label_budget.dat")
                .find(std::to_string(sa["dagger"]["labels"].get<int64_t>())),
            std::string::npos);
  EXPECT_EQ(
      std::count_if(r.plots.begin(), r.plots.end(), [](const std::string& p) { return p.rfind("stage_", 0) != 0; }), 6);
}

TEST_F(Report, MissingMetricsIsAnErrorNamingTheFileAndWritesNoReport) {
  fs::path d = copy("run_a");
  fs::remove(d / "metrics.jsonl");
  std::string e = error_of([&] { il::write_report(d, quiet()); });
  EXPECT_NE(e.find("metrics.jsonl"), std::string::npos) << e;
  EXPECT_NE(e.find("missing"), std::string::npos) << e;
  EXPECT_FALSE(fs::exists(d / "report.md"));
}

TEST_F(Report, MalformedMetricsLineIsAnErrorNamingTheLine) {
  fs::path d = copy("run_b");
  std::string m = il::read_file(d / "metrics.jsonl");
  il::write_file_atomic(d / "metrics.jsonl", "{\"stage\":\"expert\",\"step\":1}\nnot json at all\n" + m);
  std::string e = error_of([&] { il::write_report(d, quiet()); });
  EXPECT_NE(e.find("metrics.jsonl:2"), std::string::npos) << e;
}

TEST_F(Report, GarbageMetricsIsAnErrorNamingTheFile) {
  fs::path d = copy("run_b");
  il::write_file_atomic(d / "metrics.jsonl", "garbage");
  std::string e = error_of([&] { il::write_report(d, quiet()); });
  EXPECT_NE(e.find("metrics.jsonl"), std::string::npos) << e;
}

TEST_F(Report, MalformedSummaryIsAnErrorNamingTheFile) {
  fs::path d = copy("run_b");
  il::write_file_atomic(d / "summary.json", "{\"stages\": {");
  std::string e = error_of([&] { il::write_report(d, quiet()); });
  EXPECT_NE(e.find("summary.json"), std::string::npos) << e;
  EXPECT_NE(e.find("malformed"), std::string::npos) << e;
}

TEST_F(Report, MissingSummaryIsAnErrorNamingTheFileAndWritesNoReport) {
  fs::path d = copy("run_b");
  fs::remove(d / "summary.json");
  std::string e = error_of([&] { il::write_report(d, quiet()); });
  EXPECT_NE(e.find("summary.json: missing"), std::string::npos) << e;
  EXPECT_FALSE(fs::exists(d / "report.md"));
}

// A corrupt eval.json is named too.
TEST_F(Report, CorruptEvalJsonIsAnErrorNamingTheFile) {
  fs::path d = copy("run_a");
  il::write_file_atomic(d / "eval_bc" / "eval.json", "[1, 2");
  std::string e = error_of([&] { il::write_report(d, quiet()); });
  EXPECT_NE(e.find("eval_bc/eval.json"), std::string::npos) << e;
}

TEST_F(Report, MissingGnuplotIsAClearError) {
  fs::path d = copy("run_a");
  auto o = quiet();
  o.gnuplot = "/nonexistent/gnuplot";
  std::string e = error_of([&] { il::write_report(d, o); });
  EXPECT_NE(e.find("gnuplot not found"), std::string::npos) << e;
  EXPECT_NE(e.find("gnuplot-nox"), std::string::npos) << e;
}

TEST_F(Report, CommandLineReportOfARunWritesItsReport) {
  fs::path d = copy("run_a");
  std::string err;
  EXPECT_EQ(run(il::test::runner() + " report --no-video " + d.string(), &err), 0) << err;
  EXPECT_TRUE(fs::is_regular_file(d / "report.html"));
}

TEST_F(Report, CommandLineReportOfSeveralRunsWritesTheAggregateToOut) {
  fs::path d = copy("run_a"), b = copy("run_b");
  std::string err;
  EXPECT_EQ(run(il::test::runner() + " report --no-video --out " + (tmp_ / "agg").string() + " " + d.string() + " " +
                    b.string(),
                &err),
            0)
      << err;
  EXPECT_TRUE(fs::is_regular_file(tmp_ / "agg" / "report.md"));
}

TEST_F(Report, CommandLineReportOfARunWithoutSummaryFailsNamingTheFile) {
  fs::path b = copy("run_b");
  fs::remove(b / "summary.json");
  std::string err;
  EXPECT_NE(run(il::test::runner() + " report --no-video " + b.string(), &err), 0);
  EXPECT_NE(err.find((b / "summary.json").string()), std::string::npos) << err;
}

// A sweep directory goes to the sweep report (or says clearly that there is none).
TEST_F(Report, CommandLineReportOfASweepDirectoryIsNotTreatedAsARun) {
  fs::create_directories(tmp_ / "sweep");
  il::write_file_atomic(tmp_ / "sweep" / "sweep.json", "{}");
  std::string err;
  int rc = run(il::test::runner() + " report " + (tmp_ / "sweep").string(), &err);
  EXPECT_EQ(err.find("summary.json"), std::string::npos) << "not treated as a sweep directory: " << err;
  if (rc != 0) {
    EXPECT_FALSE(err.empty());
  }
}

// A study ending with the `report` stage (example env: no rgb_array view, so no video).
TEST_F(Report, ReportStageAtTheEndOfAStudyWritesItsReport) {
  fs::path plugins = il::test::plugin_dir();
  for (const char* p : {"point_mass", "reach_controller", "cem", "linear", "evaluator", "report"})
    ASSERT_TRUE(fs::exists(plugins / (std::string("libil_") + p + ".so"))) << p;
  il::write_file_atomic(tmp_ / "study.yaml", R"(experiment: report_stage
seed: 0
env: {plugin: point_mass, max_steps: 50}
stages: [eval_expert, train, eval_trained, report]
compare: {expert: eval_expert}
eval_expert: {plugin: evaluator, policy: {plugin: reach_controller}, seeds: "1000:1010"}
train: {plugin: cem, policy: {plugin: linear}, iterations: 3, population: 8, episodes: 2}
eval_trained: {plugin: evaluator, checkpoint: "@train/policy", seeds: "1000:1010"}
report: {plugin: report}
)");
  std::string err;
  ASSERT_EQ(run(il::test::runner() + " " + (tmp_ / "study.yaml").string() + " --run-dir " + (tmp_ / "run").string() +
                    " --plugin-path " + plugins.string(),
                &err),
            0)
      << err;
  std::string md = il::read_file(tmp_ / "run" / "report.md");
  json s = json::parse(il::read_file(tmp_ / "run" / "summary.json"))["stages"];
  EXPECT_EQ(s["report"]["status"], "done");
  // No report plugin in this spec: the generic report, the role as written.
  EXPECT_NE(md.find("| expert (reach_controller) | scripted (reach_controller) | " +
                    f2(s["eval_expert"]["mean_reward"]) + " ± "),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("| eval_trained | cem | " + f2(s["eval_trained"]["mean_reward"])), std::string::npos) << md;
  // point_mass's own metrics as columns (none of another env's), from what its evaluations wrote.
  EXPECT_NE(md.find("| 95 % CI | Success rate | Final distance | Episode length | Expert labels |"), std::string::npos)
      << md;
  EXPECT_EQ(md.find("Tiles visited"), std::string::npos) << md;
  EXPECT_EQ(md.find("Lap completion"), std::string::npos) << md;
  for (const char* stage : {"eval_expert", "eval_trained"}) {
    const json& m = s[stage]["episode_metrics"];
    ASSERT_EQ(m.size(), 2u) << stage;
    EXPECT_EQ(m[0]["key"], "success");
    EXPECT_EQ(m[0]["kind"], "rate");
    EXPECT_EQ(m[0]["episodes"], 10);
    char b[96];
    const double dist = m[1]["mean"].get<double>();
    std::snprintf(b, sizeof b, dist < 1 ? " | %.0f %% | %.3g | %.1f |" : " | %.0f %% | %.1f | %.1f |",
                  100 * m[0]["mean"].get<double>(), dist, s[stage]["mean_length"].get<double>());
    EXPECT_NE(md.find(b), std::string::npos) << stage << " wants " << b << "\n" << md;
  }
  // The scripted controller reaches the goal: its success rate is from the episodes' final info.
  const json ej = json::parse(il::read_file(tmp_ / "run" / "eval_expert" / "eval.json"));
  double wins = 0;
  for (const auto& e : ej["per_episode"]) wins += e["info"]["success"].get<double>();
  EXPECT_DOUBLE_EQ(ej["episode_metrics"][0]["mean"].get<double>(), wins / 10);
  EXPECT_EQ(md.find("Did DAgger"), std::string::npos) << md;
  EXPECT_TRUE(fs::is_regular_file(tmp_ / "run" / "report" / "rewards_boxplot.png"));
  EXPECT_TRUE(fs::is_regular_file(tmp_ / "run" / "report" / "stage_train.png"));  // cem's curves
  check_html_refs(tmp_ / "run" / "report.html");
}

// ---------------------------------------------------------------- report plugins

namespace {

// The fixture's spec.yaml with `report_sections:` replaced by `sections` ("" : none).
void set_report_sections(const fs::path& run, const std::string& sections) {
  std::string spec = il::read_file(run / "spec.yaml"), kept;
  std::istringstream in(spec);
  bool skipping = false;
  for (std::string l; std::getline(in, l);) {
    if (l.rfind("report_sections:", 0) == 0) {
      skipping = true;
      if (!sections.empty()) kept += "report_sections: " + sections + "\n";
      continue;
    }
    if (skipping && l.rfind("  - ", 0) == 0) continue;
    skipping = false;
    kept += l + "\n";
  }
  il::write_file_atomic(run / "spec.yaml", kept);
}

}  // namespace

// A report plugin's section, figure, note and role title appear in the report, with the
// parameters the spec gives it, the section before the summary.
TEST_F(Report, AReportPluginContributesItsSectionFigureAndRoleTitles) {
  fs::path d = copy("run_b");
  set_report_sections(d, "[{plugin: test_section, heading: Contributed}]");
  std::string spec = il::read_file(d / "spec.yaml");
  spec.replace(spec.find("compare: {expert: eval_expert,"), 30, "compare: {ref: eval_expert,");
  il::write_file_atomic(d / "spec.yaml", spec);
  auto r = il::write_report(d, quiet());
  std::string md = il::read_file(d / "report.md");
  json s = json::parse(il::read_file(d / "summary.json"))["stages"];
  char b[64];
  std::snprintf(b, sizeof b, "first evaluation mean: %.3f", s["eval_expert"]["mean_reward"].get<double>());
  const auto section = md.find("## Contributed\n\n" + std::string(b));
  ASSERT_NE(section, std::string::npos) << md;
  EXPECT_LT(section, md.find("## Summary"));
  EXPECT_NE(md.find("| Reference (mlp_actor_critic) | ppo |"), std::string::npos) << md;  // its role title
  EXPECT_NE(std::find(r.plots.begin(), r.plots.end(), "test_figure"), r.plots.end());
  EXPECT_EQ(png_size(d / "report" / "test_figure.png"), (std::pair<uint32_t, uint32_t>{640, 400}));
  EXPECT_NE(md.find("- test_section was here"), std::string::npos) << md;
  // Not the imitation study's: none of its sections.
  EXPECT_EQ(md.find("Did DAgger"), std::string::npos) << md;
  EXPECT_FALSE(fs::exists(d / "report" / "dagger_curve.png"));
  check_html_refs(d / "report.html");
  EXPECT_NE(il::read_file(d / "report.html").find("<h2>Contributed</h2>"), std::string::npos);
}

// Without a report plugin any run gets the generic report: its evaluations (roles as written),
// the reward boxplot, each stage's metric curves, the stages.
TEST_F(Report, ARunWithoutAReportPluginGetsTheGenericReport) {
  fs::path d = copy("run_a");
  set_report_sections(d, "");
  auto r = il::write_report(d, quiet());
  std::string md = il::read_file(d / "report.md");
  json s = json::parse(il::read_file(d / "summary.json"))["stages"];
  EXPECT_NE(md.find("| expert (mlp_actor_critic) | ppo | " + f2(s["eval_expert"]["mean_reward"]) + " ± "),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("| bc (cnn) | bc | " + f2(s["eval_bc"]["mean_reward"])), std::string::npos) << md;
  EXPECT_EQ(r.plots, (std::vector<std::string>{"rewards_boxplot", "stage_expert", "stage_bc", "stage_dagger"}));
  EXPECT_TRUE(r.missing.empty()) << r.missing.front();  // the study's figures are not expected here
  for (const char* h : {"## Summary", "## Plots", "## Stage metrics", "## Stages"})
    EXPECT_NE(md.find(h), std::string::npos) << h;
  EXPECT_EQ(md.find("Did DAgger"), std::string::npos);
  EXPECT_EQ(md.find("## Distribution shift"), std::string::npos);
  // BC's train/loss and val/loss share the "loss" panel of its stage figure.
  const std::string gp = il::read_file(d / "report" / "stage_bc.gp");
  EXPECT_NE(gp.find("set title 'loss'"), std::string::npos) << gp;
  EXPECT_NE(gp.find("title 'train/loss'"), std::string::npos) << gp;
  EXPECT_NE(gp.find("title 'val/loss'"), std::string::npos) << gp;
  check_html_refs(d / "report.html");
}

// A run made before its spec named a report plugin gets the study's sections when asked
// (ReportOptions::sections, `runner report --sections NAME`).
TEST_F(Report, SectionsOfAReportPluginCanBeAskedForARunWhoseSpecNamesNone) {
  fs::path d = copy("run_a");
  set_report_sections(d, "");
  auto o = quiet();
  o.sections = {"imitation_report"};
  il::write_report(d, o);
  std::string md = il::read_file(d / "report.md");
  EXPECT_NE(md.find("## Did DAgger fix BC's distribution shift?"), std::string::npos) << md;
  EXPECT_NE(md.find("| DAgger (cnn) | dagger |"), std::string::npos) << md;
  std::string err;
  fs::path c = copy("run_b");
  set_report_sections(c, "");
  EXPECT_EQ(run(il::test::runner() + " report --no-video --sections imitation_report " + c.string(), &err), 0) << err;
  EXPECT_NE(il::read_file(c / "report.md").find("## Distribution shift"), std::string::npos);
}

// imitation_report compares the roles its parameters name, so a study may call them otherwise;
// the same role twice is a spec error naming the plugin.
TEST_F(Report, ImitationReportTakesItsRoleNamesAsParameters) {
  fs::path d = copy("run_a");
  set_report_sections(d, "[{plugin: imitation_report, expert: teacher, bc: clone}]");
  std::string spec = il::read_file(d / "spec.yaml");
  const auto at = spec.find("compare: {expert: eval_expert, bc: eval_bc,");
  ASSERT_NE(at, std::string::npos) << spec;
  spec.replace(at, 44, "compare: {teacher: eval_expert, clone: eval_bc,");
  il::write_file_atomic(d / "spec.yaml", spec);
  il::write_report(d, quiet());
  std::string md = il::read_file(d / "report.md");
  json s = json::parse(il::read_file(d / "summary.json"))["stages"];
  EXPECT_NE(md.find("## Did DAgger fix BC's distribution shift?"), std::string::npos) << md;
  EXPECT_NE(md.find("- **BC vs expert:** " + fmt1(s["eval_bc"]["mean_reward"], "%.1f") + " against " +
                    fmt1(s["eval_expert"]["mean_reward"], "%.1f")),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("| BC (cnn) | bc | "), std::string::npos) << md;  // the plugin's title for `clone`

  // The same role twice: the plugin is refused (a note; `runner validate` refuses the spec).
  set_report_sections(d, "[{plugin: imitation_report, bc: expert}]");
  auto r = il::write_report(d, quiet());
  ASSERT_FALSE(r.notes.empty());
  std::string notes;
  for (const auto& n : r.notes) notes += n + "\n";
  EXPECT_NE(notes.find("imitation_report"), std::string::npos) << notes;
  EXPECT_NE(notes.find("three different compare: roles"), std::string::npos) << notes;
  EXPECT_EQ(il::read_file(d / "report.md").find("Did DAgger"), std::string::npos);
}

// A report plugin that cannot be loaded leaves the generic report, with a note naming it.
TEST_F(Report, AnUnknownReportPluginIsANoteNotAFailure) {
  fs::path d = copy("run_b");
  set_report_sections(d, "[{plugin: no_such_report}]");
  auto r = il::write_report(d, quiet());
  std::string md = il::read_file(d / "report.md");
  EXPECT_NE(md.find("report plugin no_such_report: not loaded"), std::string::npos) << md;
  EXPECT_NE(md.find("## Summary"), std::string::npos);
}

// `report_sections:` in a spec: a list of report plugins, validated like any component, with
// file:line:col errors.
TEST_F(Report, ReportSectionsInASpecAreValidated) {
  const std::string base =
      "experiment: x\nenv: {plugin: point_mass}\nstages: [ev]\nev: {plugin: evaluator, policy: {plugin: "
      "reach_controller}, seeds: \"1:3\"}\n";
  auto errors_of = [&](const std::string& extra) {
    try {
      il::parse_spec(base + extra, "s.yaml", {}, reg_);
    } catch (const il::SpecErrors& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  auto ok = il::parse_spec(base + "report_sections: [{plugin: test_section, heading: H}]\n", "s.yaml", {}, reg_);
  ASSERT_EQ(ok.report_sections.size(), 1u);
  EXPECT_EQ(ok.report_sections[0].params.get_string("heading"), "H");
  EXPECT_NE(ok.resolved_yaml.find("report_sections:\n  - plugin: test_section\n    heading: \"H\""), std::string::npos)
      << ok.resolved_yaml;
  std::string e = errors_of("report_sections: [{plugin: evaluator}]\n");
  EXPECT_NE(e.find("s.yaml:5:"), std::string::npos) << e;
  EXPECT_NE(e.find("is a evaluator, expected a report"), std::string::npos) << e;
  e = errors_of("report_sections: {plugin: test_section}\n");
  EXPECT_NE(e.find("s.yaml:5:18: error: report_sections: expected a list of report plugins"), std::string::npos) << e;
  e = errors_of("report_sections: [{plugin: test_section}, {plugin: test_section}]\n");
  EXPECT_NE(e.find("listed twice"), std::string::npos) << e;
  e = errors_of("report_sections: [{plugin: test_section, headng: H}]\n");
  EXPECT_NE(e.find("did you mean 'heading'"), std::string::npos) << e;
  // A spec without it resolves without it (older runs' spec.yaml stay the same text).
  EXPECT_EQ(il::parse_spec(base, "s.yaml", {}, reg_).resolved_yaml.find("report_sections"), std::string::npos);
}
