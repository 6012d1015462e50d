// Result reports of runs: `runner report RUN_DIR...` and the `report` stage plugin.
//
// A report is made only from what a run directory holds (metrics.jsonl, summary.json, state.json,
// spec.yaml, each evaluator's eval.json, the collect stage's samples.png, policy checkpoints for
// the video), so it can be re-made later or on another machine. For one run it writes
//
//   RUN/report.md      the summary table, the distribution-shift table, the plots
//   RUN/report.html    the same, self-contained (PNG plots embedded as base64)
//   RUN/report/        NAME.dat (data), NAME.gp (gnuplot script), NAME.png, NAME.svg per plot,
//                      summary.csv, samples.png (copied), video.mp4 (expert | BC | DAgger) and
//                      video_poster.png (its poster frame); report.html plays the video inline
//
// Stages are recognised by what they wrote (metric keys, an eval output, samples.png), the roles
// of a comparison (expert, bc, dagger, ...) by the spec's `compare: {role: stage}`, and the
// evaluation table's columns by the episode metrics the env declared (eval.json episode_metrics);
// no plugin, stage or env is known by name. A plot whose data is absent is listed as "not in
// this run".
// Several run directories give an aggregate report (means with 95 % confidence intervals across
// runs) in ReportOptions::out. Plots need `gnuplot` (Debian: gnuplot-nox) on PATH (or
// $IL_GNUPLOT); a missing gnuplot is an il::Error. Errors (missing or malformed metrics.jsonl /
// summary.json) are il::Error naming the file.
#pragma once
#include <filesystem>
#include <string>
#include <vector>

namespace il {

class PluginRegistry;

struct ReportOptions {
  bool video = true;                   // needs `registry`; skipped (with a note) without one
  PluginRegistry* registry = nullptr;  // to load the policies and the env for the video
  int64_t video_seed = -1;             // -1: the first seed of the expert's evaluation
  int64_t video_max_steps = 1000;      // cap on the episode length of the video
  int video_fps = 50;
  // "h264": H.264 (avc1, through OpenCV's FFmpeg backend), which browsers play; MPEG-4 Part 2
  // (mp4v), with a note and a warning, when that encoder is missing. "mp4v": MPEG-4 Part 2 only.
  std::string video_codec = "h264";
  std::filesystem::path out;  // several runs: the aggregate folder (default: parent/report-<n>)
  std::string gnuplot;        // the gnuplot executable (default: $IL_GNUPLOT, else `gnuplot`)
  bool quiet = false;         // no progress lines on stderr
};

struct ReportResult {
  std::filesystem::path dir;  // where report.md / report.html were written
  std::filesystem::path markdown, html;
  std::vector<std::string> plots;    // plot names produced (report/NAME.png/.svg)
  std::vector<std::string> missing;  // plots skipped: "NAME: why"
  std::vector<std::string> notes;    // other remarks (e.g. why there is no video)
  std::string video_codec;           // the video's codec as found in the file ("avc1", "mp4v"); "": no video
};

// One run directory: the report is written into it.
ReportResult write_report(const std::filesystem::path& run_dir, const ReportOptions& options = {});
// Several run directories (e.g. seeds): an aggregate report in options.out (or the default).
ReportResult write_multi_report(const std::vector<std::filesystem::path>& run_dirs, const ReportOptions& options = {});
// The default aggregate folder for several runs: their common parent / report-<n> (the first
// n = 1, 2, ... not yet taken).
std::filesystem::path default_aggregate_dir(const std::vector<std::filesystem::path>& run_dirs);

}  // namespace il
