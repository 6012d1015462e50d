// runner report RUN_DIR... [--out DIR] [--no-video] [--video-codec h264|mp4v] [--each]
// [--sections NAME]: result reports (il/report.h).
//   one RUN_DIR        RUN_DIR/report.md, RUN_DIR/report.html and RUN_DIR/report/ (plots, data,
//                      gnuplot scripts, summary.csv, what the report plugins add)
//   several RUN_DIRs   an aggregate report (means with 95 % CIs across runs) in --out (default:
//                      their common parent/report-<n>); --each also re-makes every run's own
//   a sweep directory  (it holds sweep.json) the sweep report, il::write_sweep_report
#include <CLI/CLI.hpp>
#include <iostream>

#include "commands.h"
#include "il/error.h"
#include "il/files.h"
#include "il/registry.h"
#include "il/report.h"
#include "il/sweep.h"

namespace fs = std::filesystem;

namespace {

struct ReportArgs {
  std::vector<std::string> dirs;
  std::string out, gnuplot, video_codec = "h264";
  std::vector<std::string> sections;
  bool no_video = false, video = false, each = false;
  int64_t video_seed = -1, video_steps = 1000;
} g_args;

}  // namespace

void setup_report(CLI::App& cmd) {
  auto* c = &cmd;
  c->add_option("run_dirs", g_args.dirs, "Run directories (several: an aggregate report), or a sweep directory")
      ->required();
  c->add_option("--out", g_args.out, "Aggregate report folder for several runs (default: common parent/report-<n>)");
  c->add_flag("--no-video", g_args.no_video, "Skip the side-by-side video (faster)");
  c->add_flag("--video", g_args.video, "Make the video (the default)");
  c->add_option("--video-seed", g_args.video_seed,
                "Episode seed of the video (default: the expert's first evaluation seed)");
  c->add_option("--video-steps", g_args.video_steps, "Cap on the video episode length")->check(CLI::Range(1, 100000));
  c->add_option("--video-codec", g_args.video_codec,
                "h264 (browsers play it; mp4v with a note when the encoder is missing) or mp4v")
      ->check(CLI::IsMember({"h264", "mp4v"}));
  c->add_option("--sections", g_args.sections,
                "Report plugin to add besides those the spec names (report_sections:), e.g. imitation_report "
                "(repeatable, or comma-separated)")
      ->allow_extra_args(false)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll)
      ->delimiter(',');
  c->add_flag("--each", g_args.each, "With several runs: also write each run's own report");
  c->add_option("--gnuplot", g_args.gnuplot, "The gnuplot executable (default: $IL_GNUPLOT or gnuplot on PATH)");
}

int run_report(const RunnerContext& context) {
  if (g_args.dirs.size() == 1 && il::entry_exists(fs::path(g_args.dirs[0]) / "sweep.json")) {
    il::PluginRegistry reg = context.registry();
    il::write_sweep_report(g_args.dirs[0], &reg);
    std::cout << (fs::path(g_args.dirs[0]) / "report").string() << "\n";
    return 0;
  }
  il::PluginRegistry reg = context.registry();
  il::ReportOptions o;
  o.video = !g_args.no_video;
  o.plugins = &reg;
  o.video_seed = g_args.video_seed;
  o.video_max_steps = g_args.video_steps;
  o.video_codec = g_args.video_codec;
  o.gnuplot = g_args.gnuplot;
  o.out = g_args.out;
  o.sections = g_args.sections;
  std::vector<fs::path> dirs(g_args.dirs.begin(), g_args.dirs.end());
  auto print = [](const il::ReportResult& r) {
    for (const auto& m : r.missing) std::cerr << "  not in this report: " << m << "\n";
    for (const auto& n : r.notes) std::cerr << "  " << n << "\n";
    std::cout << r.markdown.string() << "\n" << r.html.string() << "\n";
  };
  if (dirs.size() > 1 && g_args.each)
    for (const auto& d : dirs) print(il::write_report(d, o));
  print(il::write_multi_report(dirs, o));
  return 0;
}
