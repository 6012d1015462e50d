// CarRacing-v3 constants (docs/car_racing.md §3). Shared by the simulation and the
// renderer; values are written the way Gymnasium computes them so the doubles are identical.
#pragma once
#include <array>

namespace car_racing {

inline constexpr int STATE_W = 96, STATE_H = 96;
inline constexpr int VIDEO_W = 600, VIDEO_H = 400;
inline constexpr int WINDOW_W = 1000, WINDOW_H = 800;
inline constexpr double SCALE = 6.0;
inline constexpr double TRACK_RAD = 900 / SCALE;
inline constexpr double PLAYFIELD = 2000 / SCALE;
inline constexpr int FPS = 50;
inline constexpr double ZOOM = 2.7;
inline constexpr double TRACK_DETAIL_STEP = 21 / SCALE;
inline constexpr double TRACK_TURN_RATE = 0.31;
inline constexpr double TRACK_WIDTH = 40 / SCALE;
inline constexpr double BORDER = 8 / SCALE;
inline constexpr int BORDER_MIN_COUNT = 4;
inline constexpr double GRASS_DIM = PLAYFIELD / 20.0;
inline constexpr double MAX_SHAPE_DIM = 381.8376618407356;  // max(GRASS_DIM,...)*sqrt(2)*ZOOM*SCALE
inline constexpr int CHECKPOINTS = 12;
inline constexpr int MAX_EPISODE_STEPS = 1000;

// car_dynamics
inline constexpr double SIZE = 0.02;
inline constexpr double ENGINE_POWER = 100000000 * SIZE * SIZE;
inline constexpr double WHEEL_MOMENT_OF_INERTIA = 4000 * SIZE * SIZE;
inline constexpr double FRICTION_LIMIT = 1000000 * SIZE * SIZE;
inline constexpr double WHEEL_R = 27;
inline constexpr double WHEEL_W = 14;
inline constexpr std::array<std::array<double, 2>, 4> WHEELPOS = {{{-55, +80}, {+55, +80}, {-55, -82}, {+55, -82}}};
inline constexpr std::array<std::array<double, 2>, 4> HULL_POLY1 = {
    {{-60, +130}, {+60, +130}, {+60, +110}, {-60, +110}}};
inline constexpr std::array<std::array<double, 2>, 4> HULL_POLY2 = {{{-15, +120}, {+15, +120}, {+20, +20}, {-20, +20}}};
inline constexpr std::array<std::array<double, 2>, 8> HULL_POLY3 = {
    {{+25, +20}, {+50, -10}, {+50, -40}, {+20, -90}, {-20, -90}, {-50, -40}, {-50, -10}, {-25, +20}}};
inline constexpr std::array<std::array<double, 2>, 4> HULL_POLY4 = {{{-50, -120}, {+50, -120}, {+50, -90}, {-50, -90}}};
inline constexpr std::array<std::array<double, 2>, 4> WHEEL_POLY = {
    {{-WHEEL_W, +WHEEL_R}, {+WHEEL_W, +WHEEL_R}, {+WHEEL_W, -WHEEL_R}, {-WHEEL_W, -WHEEL_R}}};

}  // namespace car_racing
