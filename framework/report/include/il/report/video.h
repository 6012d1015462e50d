// A side-by-side video of evaluated policies: one episode each on the same seed, from the env's
// human rgb_array view (Env::render), with the step and the cumulative reward overlaid; H.264 MP4
// with its moov box first, MPEG-4 Part 2 when the H.264 encoder is missing. Report plugins choose
// which evaluations it shows.
#pragma once
#include <filesystem>
#include <string>
#include <vector>

#include "il/report.h"
#include "il/report/run_data.h"

namespace il::report {

struct VideoOutcome {
  std::string error;      // "" : written, else why there is no video
  std::string codec;      // the sample entry in the file: "avc1" (H.264) or "mp4v" (MPEG-4 Part 2)
  std::string note;       // why the video is not H.264 ("" when it is)
  bool fallback = false;  // H.264 was asked for but its encoder is missing
};
// `evals` left to right (each titled by its EvalInfo::title); needs options.plugins to load the
// envs and policies. The seed: options.video_seed, else the first evaluation's first seed.
VideoOutcome write_video(const RunData& run, const std::vector<const EvalInfo*>& evals, const ReportOptions& options,
                         const fs::path& mp4, const fs::path& poster);

}  // namespace il::report
