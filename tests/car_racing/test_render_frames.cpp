// Whole-frame tests: the recorded Gymnasium reset observations, fast path == reference oracle.
#include <box2d/box2d.h>

#include <cmath>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <string>
#include <vector>

#include "constants.h"
#include "render/renderer.h"
#include "render/scene.h"

#include <gtest/gtest.h>
#include <random>

namespace car_racing::test {

inline std::string ref_dir(int seed) {
  return std::string(IL_SHARED_DIR) + "/reference/car_racing_v3/seed_" + std::to_string(seed);
}

inline Transform2f make_xf(double x, double y, double angle) {
  Transform2f t;
  t.px = float(x);
  t.py = float(y);
  float a = float(angle);
  t.s = sinf(a);  // b2Rot::Set
  t.c = cosf(a);
  return t;
}

// The vertex order Box2D stores after b2PolygonShape::Set (gift wrapping from the rightmost point).
template <size_t N>
FixturePoly stored_poly(const std::array<std::array<double, 2>, N>& poly) {
  b2Vec2 v[N];
  for (size_t i = 0; i < N; ++i) v[i].Set(float(poly[i][0] * SIZE), float(poly[i][1] * SIZE));
  b2PolygonShape shape;
  shape.Set(v, int(N));
  FixturePoly f;
  f.count = shape.m_count;
  for (int i = 0; i < shape.m_count; ++i) f.v[i] = {shape.m_vertices[i].x, shape.m_vertices[i].y};
  return f;
}

inline void set_car_fixtures(SceneCar& car) {
  car.hull_fixtures = {stored_poly(HULL_POLY1), stored_poly(HULL_POLY2), stored_poly(HULL_POLY3),
                       stored_poly(HULL_POLY4)};
  for (auto& w : car.wheel_fixture) w = stored_poly(WHEEL_POLY);
}

struct RefScene {
  std::vector<std::array<double, 3>> colors;
  std::vector<RoadQuad> road;
  Scene scene;
  nlohmann::json track;
};

inline std::unique_ptr<RefScene> load_reset_scene(int seed) {
  auto rs = std::make_unique<RefScene>();
  std::ifstream f(ref_dir(seed) + "/track.json");
  rs->track = nlohmann::json::parse(f);
  const auto& j = rs->track;
  const auto& rp = j["road_poly"];
  rs->colors.reserve(rp.size());
  for (const auto& e : rp) rs->colors.push_back({e["color"][0], e["color"][1], e["color"][2]});
  for (size_t i = 0; i < rp.size(); ++i) {
    RoadQuad q;
    for (int k = 0; k < 4; ++k) q.v[k] = {rp[i]["vertices"][k][0], rp[i]["vertices"][k][1]};
    q.color = &rs->colors[i];
    rs->road.push_back(q);
  }
  Scene& sc = rs->scene;
  sc.road = &rs->road;
  sc.bg_color = {j["colors"]["bg"][0], j["colors"]["bg"][1], j["colors"]["bg"][2]};
  sc.grass_color = {j["colors"]["grass"][0], j["colors"]["grass"][1], j["colors"]["grass"][2]};
  const auto& ar = j["after_reset"];
  const auto& hull = ar["hull"];
  sc.car.hull = make_xf(hull["position"][0], hull["position"][1], hull["angle"]);
  sc.car.hull_angle = float(double(hull["angle"]));
  sc.car.hull_x = float(double(hull["position"][0]));
  sc.car.hull_y = float(double(hull["position"][1]));
  for (int k = 0; k < 4; ++k) {
    const auto& w = ar["wheels"][k];
    sc.car.wheel[k] = make_xf(w["position"][0], w["position"][1], w["angle"]);
    sc.car.wheel_phase[k] = w["phase"];
    sc.hud.wheel_omega[k] = w["omega"];
  }
  set_car_fixtures(sc.car);
  double vx = hull["linear_velocity"][0], vy = hull["linear_velocity"][1];
  sc.hud.true_speed = std::sqrt(vx * vx + vy * vy);
  sc.hud.steer_joint_angle = ar["wheels"][0]["joint_angle"];
  sc.hud.hull_angular_velocity = hull["angular_velocity"];
  sc.hud.score = ar["reward_accumulated"];
  sc.t = ar["t"];
  return rs;
}

// frames/*.png as RGB bytes (imread gives BGR).
inline std::vector<uint8_t> load_png_rgb(const std::string& path, int& w, int& h) {
  cv::Mat m = cv::imread(path, cv::IMREAD_COLOR);
  w = m.cols;
  h = m.rows;
  std::vector<uint8_t> out(size_t(w) * h * 3);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int c = 0; c < 3; ++c) out[(size_t(y) * w + x) * 3 + c] = m.at<cv::Vec3b>(y, x)[2 - c];
  return out;
}

}  // namespace car_racing::test

namespace car_racing::test {
namespace {

// Score glyphs are an approximation (no reference font): rows 86-93, columns 0-26 are excluded.
bool in_text_region(int y, int x) { return y >= 86 && y <= 93 && x <= 26; }

TEST(RenderFrames, ResetFramesMatchGymnasium) {
  Renderer r;
  std::vector<uint8_t> ref(96 * 96 * 3), fast(96 * 96 * 3);
  for (int seed = 0; seed < 5; ++seed) {
    auto rs = load_reset_scene(seed);
    int w, h;
    auto png = load_png_rgb(ref_dir(seed) + "/frames/reset.png", w, h);
    ASSERT_EQ(w, 96);
    ASSERT_EQ(h, 96);
    r.render_state_pixels_reference(rs->scene, ref.data());
    r.render_state_pixels(rs->scene, fast.data());
    EXPECT_EQ(ref, fast) << "seed " << seed;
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
    std::printf("seed %d: differing pixels outside text %d, inside text %d, MAD %.5f\n", seed,
                diff_outside, diff_text, sad / (96 * 96 * 3));
    EXPECT_EQ(diff_outside, 0) << "seed " << seed;
  }
}

// The canvas at full zoom: the hull origin lands on (500, 200) before the flip, row 599 after.
TEST(RenderFrames, FullZoomCarPosition) {
  auto rs = load_reset_scene(0);
  rs->scene.t = 1.5;
  Renderer r;
  std::vector<uint8_t> out(96 * 96 * 3);
  r.render_state_pixels(rs->scene, out.data());
  EXPECT_EQ(r.canvas().mem_row(599)[500], rgb(204, 0, 0));
  const uint8_t* p = &out[(72 * 96 + 48) * 3];
  EXPECT_GT(p[0], 150);
  EXPECT_LT(p[1], 60);
  EXPECT_LT(p[2], 60);
  std::vector<uint8_t> ref(96 * 96 * 3);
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
  for (int it = 0; it < 60; ++it) {
    auto rs = load_reset_scene(it % 5);
    Scene& sc = rs->scene;
    const auto& track = rs->track["track"];
    double x, y, a;
    int mode = it % 4;
    if (mode == 3) {  // near or beyond the playfield edge
      x = (u(rng) < 0.5 ? -1 : 1) * (300 + 60 * u(rng));
      y = (u(rng) * 2 - 1) * 340;
      a = u(rng) * 20 - 10;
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
    if (it < 8) {  // rgb_array fast downscale against the literal smoothscale of the same canvas
      r.render_rgb_array(sc, vfast.data());
      smoothscale_reference(r.canvas(), vref.data(), 600, 400);
      ASSERT_EQ(vref, vfast) << "scene " << it;
    }
  }
}

}  // namespace
}  // namespace car_racing::test
