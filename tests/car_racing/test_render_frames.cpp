// Whole-frame tests: the recorded Gymnasium reset observations, fast path == reference oracle.
#include <gtest/gtest.h>

#include <random>

#include "render/bench/ref_scene.h"
#include "render/renderer.h"

namespace car_racing::test {
namespace {

// Score glyphs are an approximation (no reference font): rows 86-93, columns 0-26 are excluded.
bool in_text_region(int y, int x) { return y >= 86 && y <= 93 && x <= 26; }

TEST(RenderFrames, ResetFramesMatchGymnasium) {
  Renderer r;
  std::vector<uint8_t> ref(96 * 96 * 3);
  for (int seed = 0; seed < 5; ++seed) {
    auto rs = load_reset_scene(seed);
    int w, h;
    auto png = load_png_rgb(ref_dir(seed) + "/frames/reset.png", w, h);
    ASSERT_EQ(w, 96);
    ASSERT_EQ(h, 96);
    r.render_state_pixels_reference(rs->scene, ref.data());
    int diff_outside = 0, diff_text = 0;
    double sad = 0;
    for (int y = 0; y < 96; ++y)
      for (int x = 0; x < 96; ++x) {
        bool d = false;
        for (int c = 0; c < 3; ++c) {
          int a = ref[(y * 96 + x) * 3 + c], b = png[(y * 96 + x) * 3 + c];
          sad += std::abs(a - b);
          d |= a != b;
        }
        if (d) (in_text_region(y, x) ? diff_text : diff_outside)++;
      }
    std::printf("seed %d: differing pixels outside text %d, inside text %d, MAD %.5f\n", seed, diff_outside, diff_text,
                sad / (96 * 96 * 3));
    EXPECT_EQ(diff_outside, 0) << "seed " << seed;
  }
}

TEST(RenderFrames, FastEqualsReferenceOnTheRecordedResetScenes) {
  Renderer r;
  std::vector<uint8_t> ref(96 * 96 * 3), fast(96 * 96 * 3);
  for (int seed = 0; seed < 5; ++seed) {
    auto rs = load_reset_scene(seed);
    r.render_state_pixels_reference(rs->scene, ref.data());
    r.render_state_pixels(rs->scene, fast.data());
    EXPECT_EQ(ref, fast) << "seed " << seed;
  }
}

// The canvas at full zoom: the hull origin lands on (500, 200) before the flip, row 599 after.
TEST(RenderFrames, FullZoomPutsTheCarAtCanvasRow599AndObservationRow72) {
  auto rs = load_reset_scene(0);
  rs->scene.t = 1.5;
  Renderer r;
  std::vector<uint8_t> out(96 * 96 * 3);
  r.render_state_pixels_canvas(rs->scene, out.data());
  EXPECT_EQ(r.canvas().mem_row(599)[500], rgb(204, 0, 0));
  r.render_state_pixels(rs->scene, out.data());
  const uint8_t* p = &out[(72 * 96 + 48) * 3];
  EXPECT_GT(p[0], 150);
  EXPECT_LT(p[1], 60);
  EXPECT_LT(p[2], 60);
}

TEST(RenderFrames, FastEqualsReferenceAtFullZoom) {
  auto rs = load_reset_scene(0);
  rs->scene.t = 1.5;
  Renderer r;
  std::vector<uint8_t> out(96 * 96 * 3), ref(96 * 96 * 3);
  r.render_state_pixels_canvas(rs->scene, out.data());  // the canvas variant first, as the position test does
  r.render_state_pixels(rs->scene, out.data());
  r.render_state_pixels_reference(rs->scene, ref.data());
  EXPECT_EQ(ref, out);
}

// Random poses, zooms, colours and HUD values, including cars near the playfield edge where the
// black outside shows: the fast path must stay bit-identical to the oracle.
TEST(RenderFrames, FastEqualsReferenceRandomScenes) {
  std::mt19937_64 rng(12345);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Renderer r;
  std::vector<uint8_t> ref(96 * 96 * 3), fast(96 * 96 * 3);
  std::vector<uint8_t> vref(400 * 600 * 3), vfast(400 * 600 * 3);
  for (int it = 0; it < 100; ++it) {
    auto rs = load_reset_scene(it % 5);
    Scene& sc = rs->scene;
    const auto& track = rs->track["track"];
    double x, y, a;
    int mode = it % 4;
    if (mode == 3) {  // near or beyond the playfield edge
      x = (u(rng) < 0.5 ? -1 : 1) * (300 + 60 * u(rng));
      y = (u(rng) * 2 - 1) * 340;
      a = u(rng) * 20 - 10;
      if (it % 8 == 7) {  // far outside: screen coordinates beyond int16 wrap around in gfxdraw
        x *= 6;
        y *= 6;
      }
    } else {
      const auto& tp = track[size_t(u(rng) * track.size())];
      x = double(tp[2]) + u(rng) * 10 - 5;
      y = double(tp[3]) + u(rng) * 10 - 5;
      a = double(tp[1]) + u(rng) - 0.5;
    }
    if (it % 7 == 0) a = M_PI / 2 * int(u(rng) * 5);  // Vector2.rotate_rad's exact quarter turns
    sc.car.hull = make_xf(x, y, a);
    sc.car.hull_angle = float(a);
    sc.car.hull_x = float(x);
    sc.car.hull_y = float(y);
    for (int k = 0; k < 4; ++k) {
      double wa = a + (k < 2 ? u(rng) * 0.8 - 0.4 : 0.0);
      double wx = x + (k % 2 ? 0.6 : -0.6) * std::cos(a) - (k < 2 ? 1.6 : -1.6) * std::sin(a);
      double wy = y + (k % 2 ? 0.6 : -0.6) * std::sin(a) + (k < 2 ? 1.6 : -1.6) * std::cos(a);
      sc.car.wheel[k] = make_xf(wx, wy, wa);
      sc.car.wheel_phase[k] = u(rng) * 100 - 20;
      sc.hud.wheel_omega[k] = u(rng) * 200 - 50;
    }
    sc.t = mode == 0 ? u(rng) * 1.2 : 1.0 + u(rng);
    if (it % 3 == 1) {  // domain-randomisation-like colours
      sc.bg_color = {u(rng) * 210, u(rng) * 210, u(rng) * 210};
      sc.grass_color = sc.bg_color;
      int idx = int(u(rng) * 3);
      sc.grass_color[idx] += 20;
      std::array<double, 3> road = {u(rng) * 210, u(rng) * 210, u(rng) * 210};
      for (size_t i = 0; i < rs->colors.size(); ++i)
        if (rs->track["road_poly"][i]["kind"] == "tile") rs->colors[i] = road;
    }
    sc.hud.true_speed = u(rng) * 120;
    sc.hud.steer_joint_angle = u(rng) * 0.8 - 0.4;
    sc.hud.hull_angular_velocity = u(rng) * 10 - 5;
    sc.hud.score = u(rng) * 2000 - 200;
    r.render_state_pixels_reference(sc, ref.data());
    r.render_state_pixels(sc, fast.data());
    ASSERT_EQ(ref, fast) << "scene " << it;
    r.render_state_pixels_canvas(sc, fast.data());
    ASSERT_EQ(ref, fast) << "canvas variant, scene " << it;
    if (it < 8) {  // rgb_array fast downscale against the literal smoothscale of the same canvas
      r.render_rgb_array(sc, vfast.data());
      smoothscale_reference(r.canvas(), vref.data(), 600, 400);
      ASSERT_EQ(vref, vfast) << "scene " << it;
    }
  }
}

}  // namespace
}  // namespace car_racing::test
