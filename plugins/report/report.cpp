// report: the last stage of a study: writes the run's report (il/report.h) into the run
// directory — report.md, report.html and report/ (plots with their data and gnuplot scripts,
// summary.csv, what the spec's report plugins add, e.g. imitation_report's video). Same as
// `runner report RUN_DIR` afterwards. The roles it compares come from the spec's top-level
// `compare: {role: STAGE, ...}`, the study's sections from its `report_sections:`.
#include <spdlog/spdlog.h>

#include "il/algorithm.h"
#include "il/report.h"
#include "il/stage.h"

namespace {

// The options, each declared once (il::declare_fields): name, default, doc and range together.
struct ReportArgs {
  bool video = true;
  int64_t video_seed = -1;
  int64_t video_steps = 1000;
  std::string video_codec = "h264";
  template <class F>
  void fields(F& f) {
    f("video", video, "Let report plugins render their video (imitation_report: expert | BC | DAgger)");
    f("video_seed", video_seed, "Episode seed of the video (-1: the expert evaluation's first seed)").min(-1);
    f("video_steps", video_steps, "Cap on the video episode length").range(1, 100000);
    f("video_codec", video_codec,
      "h264: H.264, which browsers play (mp4v with a note when the encoder is missing); mp4v: MPEG-4 Part 2 only")
        .choices({"h264", "mp4v"});
  }
};

class ReportStage final : public il::Algorithm {
 public:
  void run(il::StageContext& ctx) override {
    const auto a = il::read_fields<ReportArgs>(ctx.params());
    il::ReportOptions o;
    o.video = a.video;
    o.video_seed = a.video_seed;
    o.video_max_steps = a.video_steps;
    o.video_codec = a.video_codec;
    o.plugins = &ctx.plugins();
    o.quiet = true;
    auto r = il::write_report(ctx.run_dir(), o);
    for (const auto& m : r.missing) ctx.log().info("report: not in this run: {}", m);
    for (const auto& n : r.notes) ctx.log().info("report: {}", n);
    ctx.log().info("report: {} ({} plots)", r.html.string(), r.plots.size());
    ctx.summary()["markdown"] = r.markdown.string();
    ctx.summary()["html"] = r.html.string();
    ctx.summary()["plots"] = r.plots;
    ctx.summary()["missing"] = r.missing;
    if (!r.video_codec.empty()) ctx.summary()["video_codec"] = r.video_codec;
  }
};

void describe(il::Schema& s) { il::declare_fields<ReportArgs>(s); }

il::PluginObject* create(const il::Params&, const il::CreateContext&) { return new ReportStage(); }
const char* const kOutputs[] = {nullptr};

}  // namespace

IL_PLUGIN(il::PluginKind::Algorithm, "Writes the run's report: plots, summary tables, side-by-side video", nullptr,
          describe, create, kOutputs)
