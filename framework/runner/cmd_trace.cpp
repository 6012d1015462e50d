// runner trace ENV --seed S --schedule FILE --out DIR: one episode under an open-loop action
// schedule, written in the layout of tests/data/car_racing_v3/seed_*/ so any seed can be
// compared with a recording of the real environment:
//   DIR/track.json       env_id, seed and the env's trace_json("episode") fields
//   DIR/trajectory.json  the schedule and one record per step: step, action, reward, terminated,
//                        truncated, info, the env's trace_json("step") fields, obs_mean_rgb
//   DIR/frames/          reset.png and step_KKK.png (from the observation's pixels part)
// FILE is JSON with "action_schedule": [[first_step, last_step_inclusive, a0, a1, ...], ...] and
// "num_steps"; a reference trajectory.json is a valid FILE. The run stops early at the episode's end.
#include <zlib.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "commands.h"
#include "il/env.h"
#include "il/files.h"
#include "il/observation.h"
#include "tool_env.h"
#include "trace_schedule.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

struct TraceOptions {
  std::string env;
  uint64_t seed = 0;
  std::string schedule, out;
  std::vector<std::string> params;
  std::vector<int> frames = {0, 1, 10, 50, 100, 200, 299};
} g_opt;

// An 8-bit RGB PNG: zlib stream of filter-0 rows, chunks with CRC-32 (what every reader accepts).
void write_png_rgb(const fs::path& path, const uint8_t* rgb, int w, int h) {
  std::vector<uint8_t> raw;
  raw.reserve(static_cast<std::size_t>(h) * (w * 3 + 1));
  for (int y = 0; y < h; ++y) {
    raw.push_back(0);
    raw.insert(raw.end(), rgb + static_cast<std::size_t>(y) * w * 3, rgb + static_cast<std::size_t>(y + 1) * w * 3);
  }
  uLongf zlen = compressBound(static_cast<uLong>(raw.size()));
  std::vector<uint8_t> z(zlen);
  if (compress2(z.data(), &zlen, raw.data(), static_cast<uLong>(raw.size()), 6) != Z_OK)
    throw il::Error(path.string() + ": PNG compression failed");
  z.resize(zlen);
  std::string png = "\x89PNG\r\n\x1a\n";
  auto be32 = [](std::string& s, uint32_t v) {
    for (int k = 3; k >= 0; --k) s.push_back(static_cast<char>((v >> (8 * k)) & 0xff));
  };
  auto chunk = [&](const char* type, const uint8_t* data, std::size_t n) {
    be32(png, static_cast<uint32_t>(n));
    std::string body(type, 4);
    body.append(reinterpret_cast<const char*>(data), n);
    png += body;
    be32(png,
         static_cast<uint32_t>(crc32(0, reinterpret_cast<const Bytef*>(body.data()), static_cast<uInt>(body.size()))));
  };
  std::string ihdr;
  be32(ihdr, static_cast<uint32_t>(w));
  be32(ihdr, static_cast<uint32_t>(h));
  ihdr += std::string("\x08\x02\x00\x00\x00", 5);  // 8 bits, RGB, deflate, no filter choice, no interlace
  chunk("IHDR", reinterpret_cast<const uint8_t*>(ihdr.data()), ihdr.size());
  chunk("IDAT", z.data(), z.size());
  chunk("IEND", nullptr, 0);
  il::write_file_atomic(path, png);
}

json parse_object(const std::string& text, const char* what) {
  json j = json::parse(text, nullptr, false);
  if (!j.is_object())
    throw il::Error(std::string("trace: the env's trace_json(\"") + what + "\") is not a JSON object");
  return j;
}

// The part frames are taken from: "pixels", else any uint8 (H, W, 3) part; -1 if none.
int frame_part(const il::ObservationSpace& space) {
  int best = -1;
  for (std::size_t i = 0; i < space.parts.size(); ++i) {
    const auto& b = space.parts[i].box;
    if (b.dtype != il::DType::UInt8 || b.shape.size() != 3 || b.shape[2] != 3) continue;
    if (space.parts[i].name == "pixels") return static_cast<int>(i);
    if (best < 0) best = static_cast<int>(i);
  }
  return best;
}

int trace(const RunnerContext& ctx) {
  il::PluginRegistry reg = ctx.registry();
  auto env = reg.create_as<il::Env>(tool::env_component(reg, g_opt.env, g_opt.params));
  const auto& act_space = env->action_space();
  const auto dim = static_cast<std::size_t>(act_space.dim());

  tool::TraceSchedule sched;
  // Through the guard: a FIFO or device as the schedule is an error, not a hang.
  sched = tool::parse_trace_schedule(il::read_file(g_opt.schedule, 16u << 20), dim, g_opt.schedule, act_space.str());
  const int64_t num_steps = sched.num_steps;

  fs::path out = g_opt.out;
  fs::create_directories(out / "frames");
  il::ObservationBatch batch(env->observation_space(), 1);
  il::Observation obs = batch.at(0);
  const int fp = frame_part(env->observation_space());
  // Only the parts this trace reads; the env may skip the rest.
  std::vector<std::string> parts = env->observation_space().names();
  env->request_parts(parts);
  std::set<int> frames(g_opt.frames.begin(), g_opt.frames.end());
  auto save_frame = [&](const std::string& name) {
    if (fp < 0) return;
    const auto& shape = env->observation_space().parts[fp].box.shape;
    write_png_rgb(out / "frames" / (name + ".png"), obs.bytes(fp), static_cast<int>(shape[1]),
                  static_cast<int>(shape[0]));
  };
  auto mean_rgb = [&]() {
    const auto& b = env->observation_space().parts[fp].box;
    const uint8_t* p = obs.bytes(fp);
    double s[3] = {0, 0, 0};
    for (int64_t i = 0; i < b.numel(); ++i) s[i % 3] += p[i];
    const double n = static_cast<double>(b.numel() / 3);
    return json::array({s[0] / n, s[1] / n, s[2] / n});
  };

  il::Info info;
  env->reset(g_opt.seed, obs, info);
  json track = {{"env_id", g_opt.env}, {"seed", g_opt.seed}};
  track.update(parse_object(env->trace_json("episode"), "episode"));
  save_frame("reset");

  json steps = json::array();
  json ended = nullptr;
  std::vector<float> action(dim);
  bool warned = false;
  for (int64_t k = 0; k < num_steps; ++k) {
    const tool::TraceSchedule::Row* row = sched.at(k);
    if (!row && !warned) {
      std::cerr << "trace: step " << k << " is not covered by the schedule; using a zero action\n";
      warned = true;
    }
    for (std::size_t i = 0; i < dim; ++i) action[i] = row ? row->action[i] : 0.0f;
    info.clear();
    il::StepResult r = env->step(action, obs, info);
    json rec = {{"step", k}};
    json ja = json::array();
    for (float a : action) ja.push_back(static_cast<double>(a));  // the float32 values the env received
    rec["action"] = ja;
    rec["reward"] = r.reward;
    rec["terminated"] = r.terminated;
    rec["truncated"] = r.truncated;
    json ji = json::object();
    for (const auto& [key, v] : info.items()) ji[key] = v;
    rec["info"] = ji;
    rec.update(parse_object(env->trace_json("step"), "step"));
    if (fp >= 0) rec["obs_mean_rgb"] = mean_rgb();
    steps.push_back(std::move(rec));
    if (frames.count(static_cast<int>(k))) {
      char name[32];
      std::snprintf(name, sizeof name, "step_%03d", static_cast<int>(k));
      save_frame(name);
    }
    if (r.terminated || r.truncated) {
      ended = k;
      break;
    }
  }

  json traj = {{"env_id", g_opt.env},
               {"seed", g_opt.seed},
               {"num_steps", num_steps},
               {"episode_ended_at_step", ended},
               {"action_schedule_format", "[first_step, last_step_inclusive, action...]"},
               {"action_schedule", sched.rows_json},
               {"step_convention",
                "record k is taken right after the k-th env.step(action_k) call (0-based) following "
                "reset(seed); frames/step_KKK.png is the obs it returned"},
               {"steps", std::move(steps)}};
  il::write_file_atomic(out / "track.json", track.dump(1) + "\n");
  il::write_file_atomic(out / "trajectory.json", traj.dump(1) + "\n");
  if (fp < 0) std::cerr << "trace: " << g_opt.env << " has no RGB observation part; no frames written\n";
  std::cout << out.string() << "\n";
  return 0;
}

}  // namespace

void setup_trace(CLI::App& cmd) {
  auto* c = &cmd;
  c->add_option("env", g_opt.env, "Environment plugin")->required();
  c->add_option("--seed", g_opt.seed, "reset(seed)")->required();
  c->add_option("--schedule", g_opt.schedule,
                "JSON with action_schedule [[first, last_inclusive, a...], ...] and num_steps (a reference "
                "trajectory.json works)")
      ->required();
  c->add_option("--out", g_opt.out, "Output directory")->required();
  c->add_option("--frames", g_opt.frames, "Steps whose observation is saved as frames/step_KKK.png")
      ->delimiter(',')
      ->capture_default_str();
  tool::add_param_option(c, g_opt.params);
}

int run_trace(const RunnerContext& context) { return trace(context); }
