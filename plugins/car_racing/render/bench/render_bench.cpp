// Frames/s of the reference oracle and the fast path on seed 0's recorded track; prints JSON.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>

#include "render/bench/ref_scene.h"
#include "render/renderer.h"

using namespace car_racing;

namespace {

// Car placed near track point i, heading roughly along the track (a typical full-zoom frame).
// The small heading offset matters: with the heading exactly along a straight, road edges are
// exactly vertical on screen and many rows repeat, which flatters the fast path.
void place_on_track(test::RefScene& rs, size_t i) {
  const auto& tp = rs.track["track"][i % rs.track["track"].size()];
  double a = double(tp[1]) + 0.05 * std::sin(0.7 * double(i)), x = double(tp[2]) + std::cos(0.3 * double(i)),
         y = double(tp[3]);
  Scene& sc = rs.scene;
  sc.car.hull = test::make_xf(x, y, a);
  sc.car.hull_angle = float(a);
  sc.car.hull_x = float(x);
  sc.car.hull_y = float(y);
  for (int k = 0; k < 4; ++k) sc.car.wheel[k] = test::make_xf(x, y, a);
}

// Best of 5 batches: the machine is shared, the best batch is the least disturbed one.
template <class F>
double frames_per_s(int n, F&& f) {
  double best = 0;
  for (int rep = 0; rep < 5; ++rep) {
    auto t0 = std::chrono::steady_clock::now();
    for (int i = 0; i < n; ++i) f(i);
    double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    best = std::max(best, n / s);
  }
  return best;
}

}  // namespace

int main() {
  auto rs = test::load_reset_scene(0);
  Renderer r;
  std::vector<uint8_t> out(96 * 96 * 3), video(400 * 600 * 3);
  auto ramp = [&](int i) {
    rs->scene.t = 0.02 * (1 + i % 49);
    place_on_track(*rs, size_t(i));
  };
  auto full = [&](int i) {
    rs->scene.t = 1.0 + 0.02 * i;
    place_on_track(*rs, size_t(i));
  };
  double ref_ramp = frames_per_s(10, [&](int i) {
    ramp(i);
    r.render_state_pixels_reference(rs->scene, out.data());
  });
  double ref_full = frames_per_s(10, [&](int i) {
    full(i);
    r.render_state_pixels_reference(rs->scene, out.data());
  });
  double fast_ramp = frames_per_s(500, [&](int i) {
    ramp(i);
    r.render_state_pixels(rs->scene, out.data());
  });
  double fast_full = frames_per_s(500, [&](int i) {
    full(i);
    r.render_state_pixels(rs->scene, out.data());
  });
  double video_full = frames_per_s(50, [&](int i) {
    full(i);
    r.render_rgb_array(rs->scene, video.data());
  });
  std::printf(
      "{\"reference_zoom_ramp_fps\": %.1f, \"reference_full_zoom_fps\": %.1f, "
      "\"fast_zoom_ramp_fps\": %.1f, \"fast_full_zoom_fps\": %.1f, \"rgb_array_full_zoom_fps\": %.1f}\n",
      ref_ramp, ref_full, fast_ramp, fast_full, video_full);
}
