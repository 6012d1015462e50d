// Result reports of runs: `runner report RUN_DIR...` and the `report` stage plugin.
//
// A report is made only from what a run directory holds (metrics.jsonl, summary.json, state.json,
// spec.yaml, each evaluator's eval.json, the stages' files), so it can be re-made later or on
// another machine. For one run it writes
//
//   RUN/report.md      the sections, tables and figures below
//   RUN/report.html    the same, self-contained (PNG plots embedded as base64)
//   RUN/report/        NAME.dat (data), NAME.gp (gnuplot script), NAME.png, NAME.svg per plot,
//                      summary.csv, and what report plugins add (images, a video)
//
// The framework's report is generic: the evaluations (a summary table with 95 % CIs and the
// env's declared episode metrics as columns; a reward boxplot), each stage's metric curves, the
// stages and the provenance. The roles of a comparison come from the spec's `compare: {role:
// stage}`; no plugin, stage or env is known by name. A study's own sections and figures come from
// report plugins (il/report/page.h) the spec names in `report_sections:` or
// ReportOptions::sections adds; a figure whose data is absent is listed as "not in this run".
// Several run directories give an aggregate report (means with 95 % confidence intervals across
// runs) in ReportOptions::out. Plots need `gnuplot` (Debian: gnuplot-nox) on PATH (or
// $IL_GNUPLOT); a missing gnuplot is an il::Error. Errors (missing or malformed metrics.jsonl /
// summary.json) are il::Error naming the file.
#pragma once
#include <filesystem>
#include <string>
#include <vector>

namespace il {

class PluginFactory;

struct ReportOptions {
  PluginFactory* plugins = nullptr;  // to load report plugins (and a video's policies and env)
  // Report plugins to run besides those the runs' specs name (`runner report --sections NAME`),
  // e.g. for a run made before its spec named them.
  std::vector<std::string> sections;
  // The video options are for report plugins that make one.
  bool video = true;               // needs `plugins`; skipped (with a note) without one
  int64_t video_seed = -1;         // -1: the first seed of the first evaluation shown
  int64_t video_max_steps = 1000;  // cap on the episode length of the video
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
