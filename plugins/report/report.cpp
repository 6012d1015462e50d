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

class ReportStage final : public il::Algorithm {
 public:
  void run(il::StageContext& ctx) override {
    const auto& p = ctx.params();
    il::ReportOptions o;
    o.video = p.get_bool("video");
    o.video_seed = p.get_int("video_seed");
    o.video_max_steps = p.get_int("video_steps");
    o.video_codec = p.get_string("video_codec");
    o.registry = &ctx.plugins();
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

void describe(il::Schema& s) {
  s.add_bool("video", true, "Let report plugins render their video (imitation_report: expert | BC | DAgger)");
  s.add_int("video_seed", -1, "Episode seed of the video (-1: the expert evaluation's first seed)").min(-1);
  s.add_int("video_steps", 1000, "Cap on the video episode length").range(1, 100000);
  s.add_string("video_codec", "h264",
               "h264: H.264, which browsers play (mp4v with a note when the encoder is missing); mp4v: MPEG-4 "
               "Part 2 only")
      .choices({"h264", "mp4v"});
}

il::PluginObject* create(const il::Params&, const il::CreateContext&) { return new ReportStage(); }
const char* const kOutputs[] = {nullptr};

}  // namespace

IL_PLUGIN(il::PluginKind::Algorithm, "Writes the run's report: plots, summary tables, side-by-side video", nullptr,
          describe, create, kOutputs)
