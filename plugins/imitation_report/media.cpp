// The demonstrations' sample frames and the expert | BC | DAgger video.
#include <algorithm>
#include <cmath>
#include <iostream>
#include <map>
#include <set>
#include <tuple>

#include "il/report/format.h"
#include "il/report/gnuplot.h"
#include "il/report/video.h"
#include "il/stats.h"
#include "study.h"

namespace imitation_report {

namespace fs = std::filesystem;
namespace gnuplot = il::gnuplot;
using namespace il::report;
using il::summarize;
using il::Summary;

void samples_figure(Page& page) {
  for (const auto& r : page.runs()) {
    const std::string collect = find_stages(r).collect;
    if (collect.empty()) continue;
    fs::path s = r.dir / collect / "samples.png";
    std::error_code ec;
    if (!fs::is_regular_file(s, ec)) continue;  // absent, or a FIFO, a device, a loop: not copied
    fs::copy_file(s, page.files_dir() / "samples.png", fs::copy_options::overwrite_existing);
    page.add_image("samples", "Sample expert observations",
                   "Frames of the first demonstration episode (stage " + collect + ", from " +
                       (fs::path(collect) / "samples.png").string() + ").");
    return;
  }
  page.missing("samples", "not in this run (no stage wrote a samples.png)");
}

void video_figure(Page& page, const Roles& roles) {
  const auto& opt = page.options();
  if (!opt.video) return page.note("video: skipped (--no-video)");
  if (page.multi()) return page.note("video: made per run (runner report RUN_DIR), not for an aggregate");
  if (!opt.plugins) return page.note("video: skipped (no plugin factory to load the policies)");
  page.say("video: rendering one evaluation episode per policy");
  const RunData& run = page.runs()[0];
  const fs::path mp4 = page.files_dir() / "video.mp4", poster = page.files_dir() / "video_poster.png";
  VideoOutcome v;
  try {
    v = write_video(run, {run.eval(roles.expert), run.eval(roles.bc), run.eval(roles.dagger)}, opt, mp4, poster);
  } catch (const std::exception& e) {
    v.error = e.what();
  }
  if (v.error.empty()) {
    page.result().video_codec = v.codec;
    page.note("video: report/video.mp4 (" + std::string(v.codec == "avc1" ? "H.264, " : "") + v.codec + ")");
    if (!v.note.empty()) page.note("video: " + v.note);
    // Unlike progress lines, a missing encoder is worth a warning even when quiet.
    if (v.fallback) std::cerr << "report: warning: " << v.note << "\n";
    page.add_video("video", "Video",
                   "One evaluation episode per policy on the same seed, side by side, with the step and the "
                   "cumulative reward",
                   v.note);
  } else {
    std::error_code ec;
    fs::remove(mp4, ec);
    fs::remove(poster, ec);
    page.note("video: not made: " + v.error);
  }
}

}  // namespace imitation_report
