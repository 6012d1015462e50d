// car_racing: Gymnasium's CarRacing-v3 as a framework environment. The simulation core
// (sim/car_racing_sim.h) and the renderer (render/renderer.h) do the work; this file maps them
// onto il::Env: spaces, parameters, info, skipping the render when nobody reads pixels, and the
// trace data `runner trace` writes (the field names of the recordings in tests/data/car_racing_v3).
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>

#include "il/env.h"
#include "render/renderer.h"
#include "sim/car_racing_sim.h"

namespace {

using car_racing::CarRacingSim;
using nlohmann::json;

constexpr int kPixelsBytes = car_racing::STATE_H * car_racing::STATE_W * 3;

// The options, each declared once (il::declare_fields): name, default, doc and range together.
struct CarRacingArgs {
  double lap_complete_percent = 0.95;
  bool domain_randomize = false;
  bool continuous = true;
  int64_t max_episode_steps = car_racing::MAX_EPISODE_STEPS;
  std::string physics = "box2d-2.4";
  template <class F>
  void fields(F& f) {
    f("lap_complete_percent", lap_complete_percent,
      "Fraction of tiles that must be visited before returning to the start tile ends the lap")
        .range(0, 1);
    f("domain_randomize", domain_randomize,
      "Random road, background and grass colours at every reset (docs/car_racing.md §5.6)");
    f("continuous", continuous,
      "Box([-1,0,0],[1,1,1]) actions [steer, gas, brake] if true, Discrete(5) "
      "(nothing, right, left, gas, brake) if false");
    f("max_episode_steps", max_episode_steps, "Truncation after this many steps (gym.make's TimeLimit); 0 disables it")
        .range(0, 100000000);
    f("physics", physics,
      "Whose float arithmetic steps the car: pybox2d (Box2D 2.3.0, Gymnasium's: poses equal the recordings to "
      "the bit) or box2d-2.4 (Debian's Box2D 2.4.1; the default while the published results are measured with "
      "it) (docs/car_racing.md §10.7)")
        .choices({"box2d-2.4", "pybox2d"});
  }
};

class CarRacingEnv final : public il::Env {
 public:
  explicit CarRacingEnv(const il::Params& p) : sim_(options(p)) {
    const float inf = std::numeric_limits<float>::infinity();
    obs_.parts.push_back(
        {"pixels", il::Box{{car_racing::STATE_H, car_racing::STATE_W, 3}, il::DType::UInt8, {0}, {255}}});
    obs_.parts.push_back({"state", il::Box{{car_racing::STATE_DIM}, il::DType::Float32, {-inf}, {inf}}});
    if (sim_.options().continuous) {
      act_.box = il::Box{{3}, il::DType::Float32, {-1, 0, 0}, {1, 1, 1}};
    } else {
      act_.discrete = true;
      act_.n = 5;
    }
  }

  const il::ObservationSpace& observation_space() const override { return obs_; }
  const il::ActionSpace& action_space() const override { return act_; }

  void request_parts(const std::vector<std::string>& parts) override {
    want_pixels_ = want_state_ = parts.empty();  // empty: everything, like the interface's default
    for (const auto& s : parts) {
      if (s == "pixels") want_pixels_ = true;
      if (s == "state") want_state_ = true;
    }
  }

  void reset(std::optional<uint64_t> seed, il::Observation obs, il::Info& info) override {
    sim_.reset(seed);
    after_reset_ = sim_.record();
    info.clear();  // Gymnasium's reset info is {}
    write(obs);
  }

  il::StepResult step(std::span<const float> a, il::Observation obs, il::Info& info) override {
    il::check_action(act_, a, "car_racing");
    if (!sim_.has_episode()) throw il::Error("car_racing: step() called before reset()");
    // No clipping: Gymnasium passes the float32 values on as doubles (docs/car_racing.md §4.3).
    const auto t0 = Clock::now();
    car_racing::StepResult r = act_.discrete ? sim_.step_discrete(static_cast<int>(a[0])) : sim_.step(a[0], a[1], a[2]);
    physics_s_ += seconds_since(t0);
    const int visited = sim_.tile_visited_count();
    info.set("tiles_visited", visited);
    // Gymnasium sets lap_finished on termination only; it is set on truncation too (as 0) so that
    // every episode's final info says whether the lap was completed.
    if (r.terminated || r.truncated) {
      info.set("lap_finished", r.terminated && r.lap_finished ? 1.0 : 0.0);
      info.set("tile_fraction", static_cast<double>(visited) / sim_.num_tiles());
    }
    write(obs);
    return {r.reward, r.terminated, r.truncated};
  }

  // Where the time goes, for `runner bench`: the Box2D step, and drawing the 96x96 frame (also on
  // resets). Two clock reads per phase: ~50 ns against a step of tens of microseconds.
  std::vector<std::pair<std::string, double>> phase_seconds() const override {
    return {{"physics", physics_s_}, {"render", render_s_}};
  }

  // How the car is typically driven, for `runner bench --actions drive`: any steering, gas 0.5-1,
  // light braking (uniform actions mostly brake and idle, which would time a car that barely moves).
  std::optional<il::Box> typical_action_box() const override {
    if (act_.discrete) return std::nullopt;
    return il::Box{{3}, il::DType::Float32, {-1.0f, 0.5f, 0.0f}, {1.0f, 1.0f, 0.1f}};
  }

  // What evaluations summarise and reports show per policy (from the final info above).
  std::vector<il::EpisodeMetric> episode_metrics() const override {
    return {{"tiles_visited", "Tiles visited", il::MetricKind::Mean},
            {"lap_finished", "Lap completion", il::MetricKind::Rate}};
  }

  bool render(std::vector<uint8_t>& rgb, int& width, int& height) override {
    if (!sim_.has_episode()) return false;
    width = car_racing::VIDEO_W, height = car_racing::VIDEO_H;
    rgb.resize(static_cast<std::size_t>(width) * height * 3);
    sim_.fill_scene(scene_);
    renderer_.render_rgb_array(scene_, rgb.data());
    return true;
  }

  std::string trace_json(const char* what) const override {
    if (!sim_.has_episode()) return "{}";
    const std::string w = what;
    if (w == "episode") return episode_json().dump();
    if (w == "step") return step_json(sim_.record()).dump();
    return "{}";
  }

 private:
  static car_racing::SimOptions options(const il::Params& p) {
    const auto a = il::read_fields<CarRacingArgs>(p);
    car_racing::SimOptions o;
    o.lap_complete_percent = a.lap_complete_percent;
    o.domain_randomize = a.domain_randomize;
    o.continuous = a.continuous;
    o.max_episode_steps = static_cast<int>(a.max_episode_steps);
    o.time_limit = o.max_episode_steps > 0;
    o.physics = a.physics == "pybox2d" ? car_racing::Box2DVersion::V2_3 : car_racing::Box2DVersion::V2_4;
    return o;
  }

  void write(il::Observation& obs) {
    if (want_pixels_) {
      const auto t0 = Clock::now();
      sim_.fill_scene(scene_);
      renderer_.render_state_pixels(scene_, obs.bytes(kPixels));
      render_s_ += seconds_since(t0);
    }
    if (want_state_)
      sim_.state(std::span<float, car_racing::STATE_DIM>(obs.part<float>(kState).data(), car_racing::STATE_DIM));
  }

  // Float Box2D values are widened to double, so JSON shows them as Python's repr(float(x)) does.
  static json vec2(float x, float y) { return json::array({static_cast<double>(x), static_cast<double>(y)}); }

  static json step_json(const car_racing::SimRecord& r) {
    json j;
    j["hull_position"] = vec2(r.hull.x, r.hull.y);
    j["hull_angle"] = static_cast<double>(r.hull.angle);
    j["hull_linear_velocity"] = vec2(r.hull.vx, r.hull.vy);
    j["hull_angular_velocity"] = static_cast<double>(r.hull.angular_velocity);
    j["wheel_omega"] = r.wheel_omega;
    json ja = json::array();
    for (float a : r.joint_angle) ja.push_back(static_cast<double>(a));
    j["wheel_joint_angle"] = ja;
    j["tile_visited_count"] = r.tile_visited_count;
    j["reward_accumulated"] = r.reward_accumulated;
    return j;
  }

  json episode_json() const {
    json j;
    const auto& pts = sim_.track().points;
    j["num_tiles"] = pts.size();
    j["track_generation_attempts"] = sim_.track_attempts();
    json track = json::array();
    for (const auto& p : pts) track.push_back({p.alpha, p.beta, p.x, p.y});
    j["track"] = std::move(track);
    j["colors"] = {{"road", sim_.road_color()}, {"bg", sim_.bg_color()}, {"grass", sim_.grass_color()}};
    j["car_init"] = {{"angle", pts[0].beta}, {"x", pts[0].x}, {"y", pts[0].y}};
    const auto& r = after_reset_;
    auto body = [](const car_racing::BodyState& b) {
      return json{{"position", vec2(b.x, b.y)},
                  {"angle", static_cast<double>(b.angle)},
                  {"linear_velocity", vec2(b.vx, b.vy)},
                  {"angular_velocity", static_cast<double>(b.angular_velocity)}};
    };
    json wheels = json::array();
    for (int k = 0; k < 4; ++k) {
      json wj = body(r.wheels[k]);
      wj["omega"] = r.wheel_omega[k];
      wj["phase"] = r.wheel_phase[k];
      wj["joint_angle"] = static_cast<double>(r.joint_angle[k]);
      wheels.push_back(std::move(wj));
    }
    j["after_reset"] = {{"hull", body(r.hull)}, {"wheels", std::move(wheels)}};
    return j;
  }

  static constexpr int kPixels = 0, kState = 1;
  CarRacingSim sim_;
  using Clock = std::chrono::steady_clock;
  static double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }
  double physics_s_ = 0, render_s_ = 0;  // phase_seconds()
  car_racing::Renderer renderer_;
  car_racing::Scene scene_;
  car_racing::SimRecord after_reset_;
  il::ObservationSpace obs_;
  il::ActionSpace act_;
  bool want_pixels_ = true, want_state_ = true;
};

void describe(il::Schema& s) { il::declare_fields<CarRacingArgs>(s); }

il::PluginObject* create(const il::Params& p, const il::CreateContext&) { return new CarRacingEnv(p); }

// The documentation `runner plugins car_racing` prints: spaces, info and the state layout, whose
// names come from the simulation core so they cannot drift from the code.
const char* details() {
  static const std::string text = [] {
    std::string t =
        "Gymnasium CarRacing-v3 (gymnasium 1.4.0) re-implemented on Box2D 2.4.1; tracks bit-exact, step 0\n"
        "exact, later steps drift by Box2D 2.4's joint solver (see plugins/car_racing/sim/car_racing_sim.h).\n"
        "\n"
        "Observation parts:\n"
        "  pixels  Box(0, 255, (96, 96, 3), uint8): Gymnasium's observation, pixel-exact except the score\n"
        "          glyphs. Not rendered when only 'state' is requested (state-only runs at physics speed).\n"
        "  state   Box(-inf, inf, (35,), float32): privileged vector for experts, car frame, SI units\n"
        "          (forward = hull local +y, right = hull local +x):\n";
    // One line per index; names from the sim, meanings from the layout comment in its header.
    const auto& names = car_racing::state_names();
    auto what = [](int i) -> std::string {
      static const char* wheel[4] = {"front-left", "front-right", "rear-left", "rear-right"};
      if (i == 0) return "hull velocity along its forward axis (m/s)";
      if (i == 1) return "hull velocity along its right axis (m/s)";
      if (i == 2) return "hull angular velocity (rad/s, + = counter-clockwise)";
      if (i < 7) return std::string("spin of the ") + wheel[i - 3] + " wheel (rad/s)";
      if (i == 7) return "front-left steering joint angle, wheel - hull (rad, in [-0.4, 0.4])";
      if (i == 8) return "signed distance from the nearest tile's centre line (m, + = right; road half-width 6.667)";
      if (i == 9) return "hull angle - track direction of the nearest tile (rad, [-pi, pi), + = pointing left)";
      if (i < 30) {
        const int k = (i - 10) / 2;
        return "centre-line point track[nearest + " + std::to_string(2 * (k + 1)) + "], " +
               ((i - 10) % 2 ? "forward" : "right") + " coordinate in the car frame (m)";
      }
      if (i == 30) return "tiles visited / number of tiles";
      return std::string("1 when the ") + wheel[i - 31] + " wheel touches no tile (grass), else 0";
    };
    for (int i = 0; i < car_racing::STATE_DIM; ++i) {
      char line[64];
      std::snprintf(line, sizeof line, "          %2d %-17s", i, std::string(names[i]).c_str());
      t += line + what(i) + "\n";
    }
    t += "\n"
         "Actions: continuous [steer, gas, brake], steer -1 = full left; not clipped (Gymnasium does not\n"
         "  clip; only gas is limited to [0, 1] inside the car); NaN/inf or a wrong size is an error.\n"
         "  Discrete(5) when continuous: false: 0 nothing, 1 right, 2 left, 3 gas, 4 brake.\n"
         "Reward: -0.1 per step, +1000/N per newly visited tile, -100 (and termination) off the playfield.\n"
         "Termination: lap complete (lap_complete_percent) or off the playfield. Truncation: max_episode_steps.\n"
         "Info: tiles_visited (every step); at the episode's end also lap_finished (0/1; Gymnasium sets it\n"
         "  on termination only, here on truncation too) and tile_fraction.\n"
         "render(): the 600x400 rgb_array view.";
    return t;
  }();
  return text.c_str();
}

}  // namespace

IL_PLUGIN(il::PluginKind::Env, "Gymnasium CarRacing-v3: bit-exact tracks, pixel-exact 96x96 frames, privileged state",
          details(), describe, create, nullptr)
