// The report's video: one evaluation episode per chosen policy on the same seed,
// from the env's human rgb_array view, side by side, with the step and the reward overlaid.
// Episodes run in lockstep and frames are encoded kChunk at a time, so memory stays small (~70 MB
// for three 600x400 views); a policy whose episode ended holds its last frame, marked "done". The
// file is H.264 when libavcodec has an H.264 encoder (Debian's has libx264), since browsers play
// nothing older in MP4; MPEG-4 Part 2 otherwise.
#include <algorithm>
#include <exception>
#include <mutex>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "h264.h"
#include "il/checkpoint.h"
#include "il/env.h"
#include "il/error.h"
#include "il/factory.h"
#include "il/observation.h"
#include "il/policy.h"
#include "il/report/video.h"
#include "il/rollout.h"
#include "il/threadpool.h"
#include "mp4.h"

#ifdef _OPENMP
#include <omp.h>
#endif

namespace il::report {

namespace {

struct Player {
  std::string label;
  std::shared_ptr<Env> env;
  std::shared_ptr<Policy> policy;
  ObservationBatch obs;
  Info info;
  std::size_t action_dim = 0;
  GuardedActions actions;  // the policy writes into a checked buffer, as in every rollout
  double reward = 0;
  int64_t steps = 0;
  bool done = false;
  cv::Mat frame;  // BGR, last rendered
};

cv::Mat render(Env& env) {
  std::vector<uint8_t> rgb;
  int w = 0, h = 0;
  if (!env.render(rgb, w, h) || w <= 0 || h <= 0 || rgb.size() < static_cast<std::size_t>(w) * h * 3) return {};
  cv::Mat m(h, w, CV_8UC3, rgb.data()), bgr;
  cv::cvtColor(m, bgr, cv::COLOR_RGB2BGR);
  return bgr;
}

void overlay(cv::Mat& img, const std::vector<std::string>& lines) {
  int y = 8;
  for (const auto& l : lines) {
    int base = 0;
    cv::Size s = cv::getTextSize(l, cv::FONT_HERSHEY_SIMPLEX, 0.6, 2, &base);
    cv::rectangle(img, cv::Rect(6, y, s.width + 8, s.height + base + 6), cv::Scalar(0, 0, 0), cv::FILLED);
    cv::putText(img, l, cv::Point(10, y + s.height + 3), cv::FONT_HERSHEY_SIMPLEX, 0.6, cv::Scalar(255, 255, 255), 2,
                cv::LINE_AA);
    y += s.height + base + 10;
  }
}

// The file's writer: H.264 through libavcodec (h264.h says why not through OpenCV); MPEG-4 Part 2
// through OpenCV's VideoWriter when that is asked for or libavcodec has no H.264 encoder.
struct Writer {
  H264Writer h264;
  cv::VideoWriter mp4v;
  bool use_h264 = false;

  VideoOutcome open(const ReportOptions& options, const fs::path& mp4, cv::Size size) {
    VideoOutcome out;
    if (options.video_codec == "h264") {
      bool no_encoder = false;
      const std::string e = h264.open(mp4, size.width, size.height, options.video_fps, no_encoder);
      if (e.empty()) {
        use_h264 = true;
        return out;
      }
      if (!no_encoder) {
        out.error = mp4.string() + ": " + e;
        return out;
      }
      out.fallback = true;
      out.note =
          "FFmpeg's libavcodec has no H.264 encoder (built without libx264 or openh264), so the video is MPEG-4 "
          "Part 2 (mp4v), which browsers do not play inline: open report/video.mp4 in a desktop player (VLC, mpv)";
    } else {
      out.note =
          "MPEG-4 Part 2 (mp4v), as asked (video_codec mp4v); browsers do not play it inline: open "
          "report/video.mp4 in a desktop player (VLC, mpv)";
    }
    mp4v.open(mp4.string(), cv::VideoWriter::fourcc('m', 'p', '4', 'v'), options.video_fps, size);
    if (!mp4v.isOpened()) out.error = "OpenCV cannot write " + mp4.string() + " (mp4v)";
    return out;
  }
  std::string write(const cv::Mat& frame) {
    if (use_h264) return h264.write(frame);
    mp4v.write(frame);
    return "";
  }
  std::string close() {
    if (use_h264) return h264.close();
    mp4v.release();
    return "";
  }
};

// One frame's step of every player: all act first (a torch policy computes on the thread's OpenMP
// team), then the envs step and render on that team. Results are unchanged by how steps and
// encoding interleave: each player's episode depends on its own policy and env only.
void step_players(std::vector<Player>& players, int64_t cap) {
  std::vector<std::span<const float>> acts(players.size());
  for (std::size_t i = 0; i < players.size(); ++i)
    if (!players[i].done)
      acts[i] = players[i].actions.act(*players[i].policy, players[i].obs, players[i].action_dim, true);
  const int n = static_cast<int>(players.size());
  std::exception_ptr error;
  std::mutex mu;
#pragma omp parallel for num_threads(std::max(1, compute_threads())) schedule(dynamic, 1) if (n > 1)
  for (int i = 0; i < n; ++i) {
    Player& p = players[static_cast<std::size_t>(i)];
    if (p.done) continue;
    try {
      StepResult r = p.env->step(acts[static_cast<std::size_t>(i)], p.obs.at(0), p.info);
      p.reward += r.reward;
      ++p.steps;
      p.done = r.terminated || r.truncated || p.steps >= cap;
      cv::Mat f = render(*p.env);
      if (!f.empty()) p.frame = f;
    } catch (...) {
      std::lock_guard<std::mutex> lock(mu);
      if (!error) error = std::current_exception();
    }
  }
  if (error) std::rethrow_exception(error);
}

// Frames are stepped kChunk at a time on the OpenMP team, then encoded with the team released.
// Interleaved frame by frame, x264's threads ran beside libtorch's OpenMP workers, which spin
// between regions: on 2 cores the tutorial's 1000-frame video took `runner report` 12.9 s, in
// chunks 9.1 s, with the same file byte for byte.
constexpr std::size_t kChunk = 32;

}  // namespace

VideoOutcome write_video(const RunData& run, const std::vector<const EvalInfo*>& evals, const ReportOptions& options,
                         const fs::path& mp4, const fs::path& poster) {
  auto fail = [](std::string why) {
    VideoOutcome o;
    o.error = std::move(why);
    return o;
  };
  std::vector<Player> players;
  int64_t seed = options.video_seed;
  if (!options.plugins) return fail("no plugin factory to load the policies");
  PluginFactory& reg = *options.plugins;
  // The policies act with the run's `threads`, as in its own stages (il/threadpool.h), so
  // `runner report RUN` shows the run's report stage's episodes, not ones differing in the last bits.
  int threads = 1;
  if (run.spec.IsMap() && run.spec["threads"] && run.spec["threads"].IsScalar())
    threads = std::clamp(run.spec["threads"].as<int>(1), 1, 1024);
  begin_compute_scope(threads);
  for (const EvalInfo* e : evals) {
    if (!e) continue;
    if (!e->env) return fail("no env component for stage " + e->stage + " (spec.yaml)");
    Player p;
    p.label = e->title;
    ComponentSpec env_spec = reg.parse_component(YAML::Dump(e->env), PluginKind::Env, (run.dir / "spec.yaml").string());
    p.env = reg.create_as<Env>(env_spec);
    if (!e->checkpoint.empty()) {
      if (!is_policy_checkpoint(e->checkpoint))
        return fail(e->stage + ": checkpoint " + e->checkpoint.string() + " is missing");
      p.policy = load_policy(e->checkpoint, reg);
    } else if (e->policy) {
      ComponentSpec ps =
          reg.parse_component(YAML::Dump(e->policy), PluginKind::Policy, (run.dir / "spec.yaml").string());
      CreateContext c{&p.env->observation_space(), &p.env->action_space()};
      p.policy = reg.create_as<Policy>(ps, c);
    } else {
      return fail(e->stage + ": neither a checkpoint nor a policy component to load");
    }
    if (seed < 0 && !e->seeds.empty()) seed = e->seeds.front();
    players.push_back(std::move(p));
  }
  if (players.empty()) return fail("no evaluation to show in this run");
  if (seed < 0) seed = 1000000;

  for (auto& p : players) {
    p.obs = ObservationBatch(p.env->observation_space(), 1);
    p.action_dim = static_cast<std::size_t>(p.env->action_space().dim());
    p.env->reset(static_cast<uint64_t>(seed), p.obs.at(0), p.info);
    p.frame = render(*p.env);
    if (p.frame.empty()) return fail("the env (" + p.env->component().plugin + ") has no rgb_array view (Env::render)");
  }
  const int w = players[0].frame.cols, h = players[0].frame.rows;
  // H.264 in 4:2:0 wants even sizes: an odd canvas gets a black last column / row.
  const int n = static_cast<int>(players.size());
  const cv::Size size((w * n + 1) / 2 * 2, (h + 1) / 2 * 2);
  Writer vw;
  VideoOutcome out = vw.open(options, mp4, size);
  if (!out.error.empty()) return out;
  cv::Mat canvas(size, CV_8UC3, cv::Scalar(0, 0, 0));
  bool poster_written = false;
  const int64_t cap = options.video_max_steps > 0 ? options.video_max_steps : 1000;
  std::vector<cv::Mat> pending;  // composed frames not yet encoded
  auto flush = [&]() -> std::string {
#ifdef _OPENMP
    omp_pause_resource_all(omp_pause_soft);  // no OpenMP worker spins beside x264's threads
#endif
    for (const cv::Mat& f : pending)
      if (std::string e = vw.write(f); !e.empty()) return e;
    pending.clear();
    return "";
  };
  for (int64_t t = 0;; ++t) {
    for (std::size_t i = 0; i < players.size(); ++i) {
      auto& p = players[i];
      cv::Mat f;
      if (p.frame.cols == w && p.frame.rows == h)
        f = p.frame.clone();
      else
        cv::resize(p.frame, f, cv::Size(w, h));
      overlay(f, {p.label, "step " + std::to_string(p.steps),
                  cv::format("reward %.1f", p.reward) + (p.done ? "  (done)" : "")});
      f.copyTo(canvas(cv::Rect(static_cast<int>(i) * w, 0, w, h)));
    }
    pending.push_back(canvas.clone());
    if (!poster_written && (t == 100 || t == cap)) poster_written = cv::imwrite(poster.string(), canvas);
    bool all_done = true;
    for (const auto& p : players) all_done = all_done && p.done;
    if (all_done || t >= cap) break;
    if (pending.size() >= kChunk)
      if (std::string e = flush(); !e.empty()) return fail(mp4.string() + ": " + e);
    step_players(players, cap);
  }
  if (std::string e = flush(); !e.empty()) return fail(mp4.string() + ": " + e);
  if (std::string e = vw.close(); !e.empty()) return fail(mp4.string() + ": " + e);
  if (!poster_written && !cv::imwrite(poster.string(), canvas)) return fail("cannot write " + poster.string());
  mp4_faststart(mp4);                // OpenCV's mp4v file; the H.264 one is written moov first
  out.codec = mp4_video_codec(mp4);  // what the file holds, not what was asked for
  if (out.codec.empty()) return fail(mp4.string() + " has no video track");
  if (out.note.empty() && out.codec != "avc1")
    out.note = "OpenCV wrote '" + out.codec + "' where H.264 (avc1) was asked for; browsers may not play it";
  return out;
}

}  // namespace il::report
