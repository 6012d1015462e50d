// What the renderer needs to draw one CarRacing-v3 frame (docs/car_racing.md §11). Plain data, no Box2D types,
// so the renderer can be tested from recorded states and the simulation stays renderer-agnostic.
#pragma once
#include <array>
#include <cstdint>
#include <vector>

namespace car_racing {

// A Box2D transform in float, exactly as b2Transform stores it (b2Rot: s = sinf(a), c = cosf(a)).
struct Transform2f {
  float px = 0, py = 0, s = 0, c = 1;
};

// One render-list entry (docs/car_racing.md §6.6): a tile or kerb quad in doubles with a colour pointer that the
// contact listener may overwrite in place (tiles lose their shade when touched).
struct RoadQuad {
  std::array<std::array<double, 2>, 4> v;
  const std::array<double, 3>* color;  // channels truncated to int when drawn
};

// A convex polygon as Box2D stores it for a fixture (its own vertex order, float, body-local).
struct FixturePoly {
  int count = 0;
  std::array<std::array<float, 2>, 8> v{};
};

struct SceneCar {
  Transform2f hull;
  std::array<FixturePoly, 4> hull_fixtures;  // HULL_POLY1..4 in creation order
  std::array<Transform2f, 4> wheel;          // FL, FR, RL, RR
  std::array<FixturePoly, 4> wheel_fixture;  // stored vertices of each wheel box
  std::array<double, 4> wheel_phase{};
  float hull_angle = 0;  // sweep angle (camera uses -angle)
  float hull_x = 0, hull_y = 0;
};

struct SceneHud {
  double true_speed = 0;                // |hull linear velocity|
  std::array<double, 4> wheel_omega{};  // ABS bars
  double steer_joint_angle = 0;         // wheel 0 joint angle
  double hull_angular_velocity = 0;     // gyroscope
  double score = 0;                     // env.reward at render time (before this step's -0.1)
};

struct Scene {
  std::array<double, 3> bg_color{102, 204, 102};
  std::array<double, 3> grass_color{102, 230, 102};
  const std::vector<RoadQuad>* road = nullptr;
  SceneCar car;
  SceneHud hud;
  double t = 0;  // env time; drives the zoom ramp
};

}  // namespace car_racing
