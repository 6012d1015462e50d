// Builds render Scenes from the Gymnasium recordings (tests/data/car_racing_v3) for the
// render tests and benchmark. Needs Box2D (stored fixture vertex order), nlohmann_json, OpenCV.
#pragma once
#include <box2d/box2d.h>

#include <cmath>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <string>
#include <vector>

#include "constants.h"
#include "render/scene.h"

namespace car_racing::test {

inline std::string ref_dir(int seed) {
  return std::string(IL_TEST_DATA_DIR) + "/car_racing_v3/seed_" + std::to_string(seed);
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
