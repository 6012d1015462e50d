// Scene drawing shared by the two renderers (internal to render/): the camera and draw_frame, the
// whole frame as primitive calls on a backend (a full canvas in reference_renderer.cpp, the row-op
// recorder of fast_renderer.cpp), so both draw the same primitives in the same order.
#pragma once
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <string>

#include "constants.h"
#include "render/raster.h"
#include "render/renderer.h"  // score_string
#include "render/scene.h"

namespace car_racing::frame {

struct Camera {
  Rotation rot;
  double zoom, tx, ty;
  explicit Camera(const Scene& sc)
      : rot(-double(sc.car.hull_angle)),
        zoom(0.1 * SCALE * std::max(1 - sc.t, 0.0) + ZOOM * SCALE * std::min(sc.t, 1.0)) {
    double sx = -double(sc.car.hull_x) * zoom, sy = -double(sc.car.hull_y) * zoom;
    double rx, ry;
    rot.apply(sx, sy, rx, ry);
    tx = WINDOW_W / 2 + rx;
    ty = WINDOW_H / 4 + ry;
  }
  void map(double x, double y, double& ox, double& oy) const {
    double qx, qy;
    rot.apply(x, y, qx, qy);
    ox = qx * zoom + tx;
    oy = qy * zoom + ty;
  }
};

inline uint32_t color_of(const std::array<double, 3>& c) { return rgb(int(c[0]), int(c[1]), int(c[2])); }

inline bool visible(const double* x, const double* y, int n) {
  for (int i = 0; i < n; ++i)
    if (-MAX_SHAPE_DIM <= x[i] && x[i] <= WINDOW_W + MAX_SHAPE_DIM && -MAX_SHAPE_DIM <= y[i] &&
        y[i] <= WINDOW_H + MAX_SHAPE_DIM)
      return true;
  return false;
}

// b2Mul(transform, v) in float, as Box2D computes it.
inline void b2mul(const Transform2f& t, float vx, float vy, double& ox, double& oy) {
  float x = (t.c * vx - t.s * vy) + t.px;
  float y = (t.s * vx + t.c * vy) + t.py;
  ox = x;
  oy = y;
}

inline double np_sign(double v) { return v > 0 ? 1.0 : v < 0 ? -1.0 : v; }

// The whole frame as a sequence of primitive calls on a backend B (a canvas, or the row-op
// recorder of the fast path): B::background / B::gfx take Sint16 vertices (gfxdraw), B::pg int
// vertices (pygame.draw.polygon), B::rect an opaque text rectangle; B::hud() marks the flip.
// B::gfx's last argument says that the frame draws other polygons of the same shape, translated
// (the grass squares), which a backend may use; it changes no pixel.
template <class B>
void draw_frame(B& b, const Scene& sc) {
  const Camera cam(sc);
  auto gfx_poly = [&](const double(*p)[2], int n, uint32_t c, bool clip, bool bg, bool repeats = false) {
    double x[8], y[8];
    for (int i = 0; i < n; ++i) cam.map(p[i][0], p[i][1], x[i], y[i]);
    if (clip && !visible(x, y, n)) return;
    int16_t ix[8], iy[8];
    for (int i = 0; i < n; ++i) {
      ix[i] = gfx_coord(x[i]);
      iy[i] = gfx_coord(y[i]);
    }
    if (bg)
      b.background(ix, iy, c);
    else
      b.gfx(ix, iy, n, c, repeats);
  };
  const double P = PLAYFIELD;
  const double bg[4][2] = {{P, P}, {P, -P}, {-P, -P}, {-P, P}};
  gfx_poly(bg, 4, color_of(sc.bg_color), false, true);
  const uint32_t grass = color_of(sc.grass_color);
  const double G = GRASS_DIM;
  for (int gx = -20; gx < 20; gx += 2) {
    for (int gy = -20; gy < 20; gy += 2) {
      const double q[4][2] = {
          {G * gx + G, G * gy + 0}, {G * gx + 0, G * gy + 0}, {G * gx + 0, G * gy + G}, {G * gx + G, G * gy + G}};
      gfx_poly(q, 4, grass, true, false, true);  // congruent squares: the recorder may reuse one's ops
    }
  }
  if (sc.road) {
    for (const RoadQuad& r : *sc.road) {
      const double q[4][2] = {
          {r.v[0][0], r.v[0][1]}, {r.v[1][0], r.v[1][1]}, {r.v[2][0], r.v[2][1]}, {r.v[3][0], r.v[3][1]}};
      gfx_poly(q, 4, color_of(*r.color), true, false);
    }
  }

  auto world_poly = [&](const Transform2f& t, const float(*v)[2], int n, uint32_t c) {
    int ix[8], iy[8];
    for (int i = 0; i < n; ++i) {
      double wx, wy, sx, sy;
      b2mul(t, v[i][0], v[i][1], wx, wy);
      cam.map(wx, wy, sx, sy);
      ix[i] = pg_coord(sx);
      iy[i] = pg_coord(sy);
    }
    b.pg(ix, iy, n, c);
  };
  const SceneCar& car = sc.car;
  const uint32_t hull_color = rgb(int(0.8 * 255), 0, 0), wheel_color = rgb(0, 0, 0);
  const uint32_t wheel_white = rgb(77, 77, 77);
  auto fixture = [&](const Transform2f& t, const FixturePoly& f, uint32_t c) {
    float v[8][2];
    for (int i = 0; i < f.count; ++i) {
      v[i][0] = f.v[i][0];
      v[i][1] = f.v[i][1];
    }
    world_poly(t, v, f.count, c);
  };
  for (int k = 0; k < 4; ++k) {
    fixture(car.wheel[k], car.wheel_fixture[k], wheel_color);
    double a1 = car.wheel_phase[k], a2 = car.wheel_phase[k] + 1.2;
    double s1 = std::sin(a1), s2 = std::sin(a2), c1 = std::cos(a1), c2 = std::cos(a2);
    if (s1 > 0 && s2 > 0) continue;
    if (s1 > 0) c1 = np_sign(c1);
    if (s2 > 0) c2 = np_sign(c2);
    const float stripe[4][2] = {{float(-WHEEL_W * SIZE), float(+WHEEL_R * c1 * SIZE)},
                                {float(+WHEEL_W * SIZE), float(+WHEEL_R * c1 * SIZE)},
                                {float(+WHEEL_W * SIZE), float(+WHEEL_R * c2 * SIZE)},
                                {float(-WHEEL_W * SIZE), float(+WHEEL_R * c2 * SIZE)}};
    world_poly(car.wheel[k], stripe, 4, wheel_white);
  }
  for (const FixturePoly& f : car.hull_fixtures) fixture(car.hull, f, hull_color);

  b.hud();
  const double W = WINDOW_W, H = WINDOW_H;
  const double s = W / 40.0, h = H / 40.0;
  auto pg_rect = [&](const double(*p)[2], uint32_t c) {
    int ix[4], iy[4];
    for (int i = 0; i < 4; ++i) {
      ix[i] = pg_coord(p[i][0]);
      iy[i] = pg_coord(p[i][1]);
    }
    b.pg(ix, iy, 4, c);
  };
  const double bar[4][2] = {{W, H}, {W, H - 5 * h}, {0, H - 5 * h}, {0, H}};
  pg_rect(bar, rgb(0, 0, 0));
  auto vertical = [&](int place, double val, double raw, uint32_t c) {
    if (!(std::fabs(raw) > 1e-4)) return;
    const double p[4][2] = {{place * s, H - (h + h * val)},
                            {(place + 1) * s, H - (h + h * val)},
                            {(place + 1) * s, H - h},
                            {place * s, H - h}};
    pg_rect(p, c);
  };
  auto horiz = [&](int place, double val, double raw, uint32_t c) {
    if (!(std::fabs(raw) > 1e-4)) return;
    const double p[4][2] = {
        {place * s, H - 4 * h}, {(place + val) * s, H - 4 * h}, {(place + val) * s, H - 2 * h}, {place * s, H - 2 * h}};
    pg_rect(p, c);
  };
  const SceneHud& hud = sc.hud;
  vertical(5, 0.02 * hud.true_speed, hud.true_speed, rgb(255, 255, 255));
  vertical(7, 0.01 * hud.wheel_omega[0], hud.wheel_omega[0], rgb(0, 0, 255));
  vertical(8, 0.01 * hud.wheel_omega[1], hud.wheel_omega[1], rgb(0, 0, 255));
  vertical(9, 0.01 * hud.wheel_omega[2], hud.wheel_omega[2], rgb(51, 0, 255));
  vertical(10, 0.01 * hud.wheel_omega[3], hud.wheel_omega[3], rgb(51, 0, 255));
  horiz(20, -10.0 * hud.steer_joint_angle, hud.steer_joint_angle, rgb(0, 255, 0));
  horiz(30, -0.8 * hud.hull_angular_velocity, hud.hull_angular_velocity, rgb(255, 0, 0));

  // Stand-in for FreeSansBold 42 px digits (the real glyphs need the reference font and
  // FreeType): same box metrics (digit advance 23, '-' 14, height 42), blocky 7-segment strokes.
  const std::string str = score_string(hud.score);
  int w = 0;
  for (char ch : str) w += ch == '-' ? 14 : 23;
  const int th = 42, left = 60 - w / 2, top = 750 - th / 2;
  b.rect(left, top, left + w - 1, top + th - 1, 0);
  // Segment bits: a b c d e f g (top, top-right, bottom-right, bottom, bottom-left, top-left, mid).
  static const uint8_t seg[10] = {0x3f, 0x06, 0x5b, 0x4f, 0x66, 0x6d, 0x7d, 0x07, 0x7f, 0x6f};
  const uint32_t white = rgb(255, 255, 255);
  int x = left;
  for (char ch : str) {
    if (ch == '-') {
      b.rect(x + 2, top + 19, x + 11, top + 23, white);
      x += 14;
      continue;
    }
    if (ch >= '0' && ch <= '9') {
      uint8_t m = seg[ch - '0'];
      const int x0 = x + 2, x1 = x + 20, y0 = top + 5, ym = top + 19, y1 = top + 34, t = 4;
      if (m & 0x01) b.rect(x0, y0, x1, y0 + t, white);
      if (m & 0x02) b.rect(x1 - t, y0, x1, ym, white);
      if (m & 0x04) b.rect(x1 - t, ym, x1, y1, white);
      if (m & 0x08) b.rect(x0, y1 - t, x1, y1, white);
      if (m & 0x10) b.rect(x0, ym, x0 + t, y1, white);
      if (m & 0x20) b.rect(x0, y0, x0 + t, ym, white);
      if (m & 0x40) b.rect(x0, ym - 2, x1, ym + 2, white);
    }
    x += 23;
  }
}

}  // namespace car_racing::frame
