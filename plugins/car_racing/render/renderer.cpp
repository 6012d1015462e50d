#include "render/renderer.h"

#include <emmintrin.h>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>

#include "constants.h"

namespace car_racing {

std::string score_string(double reward) {
  // Python's format rounds half to even (the default FP rounding mode) and keeps "-" for -0.
  double r = std::nearbyint(reward);
  bool neg = std::signbit(r);
  char digits[32];
  std::snprintf(digits, sizeof digits, "%.0f", std::fabs(r));
  std::string s = digits;
  size_t width = neg ? 3 : 4;
  if (s.size() < width) s.insert(0, width - s.size(), '0');
  return neg ? "-" + s : s;
}

namespace {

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

// Channels spread to bits 0, 21, 42: sums of up to 8000 samples add without carries.
inline uint64_t widen(uint32_t c) {
  return (c & 0xff) | uint64_t(c >> 8 & 0xff) << 21 | uint64_t(c >> 16 & 0xff) << 42;
}

uint32_t color_of(const std::array<double, 3>& c) { return rgb(int(c[0]), int(c[1]), int(c[2])); }

bool visible(const double* x, const double* y, int n) {
  for (int i = 0; i < n; ++i)
    if (-MAX_SHAPE_DIM <= x[i] && x[i] <= WINDOW_W + MAX_SHAPE_DIM && -MAX_SHAPE_DIM <= y[i] &&
        y[i] <= WINDOW_H + MAX_SHAPE_DIM)
      return true;
  return false;
}

// b2Mul(transform, v) in float, as Box2D computes it.
void b2mul(const Transform2f& t, float vx, float vy, double& ox, double& oy) {
  float x = (t.c * vx - t.s * vy) + t.px;
  float y = (t.s * vx + t.c * vy) + t.py;
  ox = x;
  oy = y;
}

double np_sign(double v) { return v > 0 ? 1.0 : v < 0 ? -1.0 : v; }

// The whole frame as a sequence of primitive calls on a backend B (a canvas, or the row-op
// recorder of the fast path): B::background / B::gfx take Sint16 vertices (gfxdraw), B::pg int
// vertices (pygame.draw.polygon), B::rect an opaque text rectangle; B::hud() marks the flip.
template <class B>
void draw_frame(B& b, const Scene& sc) {
  const Camera cam(sc);
  auto gfx_poly = [&](const double(*p)[2], int n, uint32_t c, bool clip, bool bg) {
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
      b.gfx(ix, iy, n, c);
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
      gfx_poly(q, 4, grass, true, false);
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

// The background square without a separate black clear: when the fill covers every row
// completely, neither the clear nor the outline can show (the fill overwrites both).
void background_fast(Canvas& cv, const int16_t* ix, const int16_t* iy, uint32_t c) {
  int miny = iy[0], maxy = iy[0];
  for (int i = 1; i < 4; ++i) {
    miny = std::min<int>(miny, iy[i]);
    maxy = std::max<int>(maxy, iy[i]);
  }
  bool all_full = true;
  int l[8], r[8];
  for (int y = 0; y < cv.h && all_full; ++y) {
    int m = (y >= miny && y <= maxy) ? gfx_fill_row_spans(ix, iy, 4, miny, maxy, y, l, r) : 0;
    all_full = m >= 1 && l[0] <= 0 && r[0] >= cv.w - 1;
  }
  if (all_full) {
    std::fill(cv.px.begin(), cv.px.end(), c);
    return;
  }
  cv.clear(0);
  gfx_aapolygon(cv, ix, iy, 4, c);
  gfx_filled_polygon(cv, ix, iy, 4, c);
}

// Draws straight onto a full canvas (the oracle, and the rgb_array view).
struct CanvasBackend {
  Canvas& cv;
  bool fast_bg;
  void background(const int16_t* ix, const int16_t* iy, uint32_t c) {
    cv.flipped = true;
    if (fast_bg) {
      background_fast(cv, ix, iy, c);
    } else {
      cv.clear(0);
      gfx(ix, iy, 4, c);
    }
  }
  void gfx(const int16_t* ix, const int16_t* iy, int n, uint32_t c) {
    gfx_aapolygon(cv, ix, iy, n, c);
    gfx_filled_polygon(cv, ix, iy, n, c);
  }
  void pg(const int* ix, const int* iy, int n, uint32_t c) { pg_polygon(cv, ix, iy, n, c); }
  void hud() { cv.flipped = false; }
  void rect(int x0, int y0, int x1, int y1, uint32_t c) {
    for (int y = std::max(y0, 0); y <= std::min(y1, cv.h - 1); ++y) {
      uint32_t* row = cv.row(y);
      for (int x = std::max(x0, 0); x <= std::min(x1, cv.w - 1); ++x) row[x] = c;
    }
  }
};

inline uint32_t shrink_value(uint32_t sum, uint32_t s_in, int frac_in, uint32_t s_last, int cnt, int recip) {
  uint32_t out = (((4 * s_last * uint32_t(cnt)) >> 16) + ((4 * s_in * uint32_t(frac_in)) >> 16) + sum) & 0xffff;
  return std::min<uint32_t>((out * uint32_t(recip)) >> 16, 255);
}

}  // namespace

// The fast path records, per canvas memory row, the pixel operations of every primitive in
// drawing order (AA outline pixels / opaque runs, and "fill polygon p on this row" markers), then
// replays each row into a 1000-pixel buffer that stays in L1 and downscales it at once. Rows
// 700-799 after the flip are always covered by the HUD's black bar, so the scene is not recorded
// there.
struct Renderer::RowRecorder {
  Renderer& r;
  bool in_hud = false;
  static constexpr int kSceneRows = WINDOW_H - 100;  // memory rows 0..699 show the scene

  // Index of a polygon colour in this frame's colour list (more than kBase: RGB-word rows only).
  uint16_t index_of(uint32_t c) {
    auto& cols = r.colors_;
    for (size_t i = 0; i < cols.size(); ++i)
      if (cols[i] == c) return uint16_t(i);
    if (cols.size() < kBase) {
      r.pal_[cols.size()] = c;
      r.wide_[cols.size()] = widen(c);
    } else {
      r.palette_full_ = true;
    }
    cols.push_back(c);
    return uint16_t(cols.size() - 1);
  }
  static PolyRec make_poly(bool gfx, const int* ix, const int* iy, int n, uint32_t c) {
    PolyRec p;
    p.gfx = gfx;
    p.n = n;
    p.c = c;
    p.miny = p.maxy = iy[0];
    for (int i = 0; i < n; ++i) {
      p.vx[i] = ix[i];
      p.vy[i] = iy[i];
      p.miny = std::min(p.miny, iy[i]);
      p.maxy = std::max(p.maxy, iy[i]);
    }
    p.ne = 0;
    for (int i = 0; i < n; ++i) {  // the fill loops' edge walk, horizontal edges dropped
      int j = i ? i - 1 : n - 1;
      Edge e;
      if (iy[j] < iy[i])
        e = {iy[j], iy[i], ix[j], ix[i] - ix[j], 0, 0};
      else if (iy[j] > iy[i])
        e = {iy[i], iy[j], ix[i], ix[j] - ix[i], 0, 0};
      else
        continue;
      e.den = uint32_t(e.yb - e.ya);
      e.inv = uint32_t((uint64_t(1) << 32) / e.den - (e.den == 1));  // den = 1: 2^32 - 1, still exact
      p.e[p.ne++] = e;
    }
    return p;
  }
  // Canvas rows the polygon can touch, and where a canvas row y is stored.
  int row_lo() const { return in_hud ? 0 : WINDOW_H - kSceneRows; }
  int mem_row(int y) const { return in_hud ? y : WINDOW_H - 1 - y; }
  // The fill's spans on rows [y0, y1] into the scratch arrays (kept for the outline filter).
  void spans(const PolyRec& p, int y0, int y1) {
    if (p.gfx) return spans_gfx(p, y0, y1);
    int l[24], rr[24];
    for (int y = y0; y <= y1; ++y) store_spans(y, l, rr, r.poly_spans(p, y, l, rr));
  }
  void store_spans(int y, const int* l, const int* rr, int m) {
    m = std::min(m, 8);  // at most n/2 crossing spans plus the horizontal edges of an 8-gon
    r.span_m_[y] = uint8_t(m);
    for (int k = 0; k < m; ++k) {
      r.span_l_[8 * y + k] = l[k];
      r.span_r_[8 * y + k] = rr[k];
    }
  }
  // SDL_gfx's spans row after row. Between two vertex rows the set of crossing edges is fixed;
  // with two of them (every convex polygon) the crossings floor(65536 (y - ya) / den) are
  // advanced by quotient and remainder instead of divided per row. Other rows (y == maxy,
  // more crossings) take the per-row routine. Same integers as gfx_fill_row_spans.
  void spans_gfx(const PolyRec& p, int y0, int y1) {
    int ys[8];
    for (int i = 0; i < p.n; ++i) {  // insertion sort of the vertex rows
      int t = i;
      while (t > 0 && ys[t - 1] > p.vy[i]) {
        ys[t] = ys[t - 1];
        --t;
      }
      ys[t] = p.vy[i];
    }
    int l[24], rr[24];
    for (int y = y0; y <= y1;) {
      if (y == p.maxy) {
        store_spans(y, l, rr, r.poly_spans(p, y, l, rr));
        ++y;
        continue;
      }
      int yend = std::min(y1, p.maxy - 1);
      for (int i = 0; i < p.n; ++i)
        if (ys[i] > y) {
          yend = std::min(yend, ys[i] - 1);
          break;
        }
      int act[8], na = 0;
      for (int i = 0; i < p.ne; ++i)
        if (p.e[i].ya <= y && y < p.e[i].yb) act[na++] = i;
      if (na != 2) {
        for (; y <= yend; ++y) store_spans(y, l, rr, r.poly_spans(p, y, l, rr));
        continue;
      }
      const Edge& e1 = p.e[act[0]];
      const Edge& e2 = p.e[act[1]];
      const int64_t n1 = int64_t(65536) * (y - e1.ya), n2 = int64_t(65536) * (y - e2.ya);
      uint32_t q1 = uint32_t(n1 / e1.den), r1 = uint32_t(n1 % e1.den);
      uint32_t q2 = uint32_t(n2 / e2.den), r2 = uint32_t(n2 % e2.den);
      const uint32_t dq1 = 65536 / e1.den, dr1 = 65536 % e1.den;
      const uint32_t dq2 = 65536 / e2.den, dr2 = 65536 % e2.den;
      const int64_t base1 = int64_t(65536) * e1.xa, base2 = int64_t(65536) * e2.xa;
      for (; y <= yend; ++y) {
        const int64_t v1 = int64_t(q1) * e1.dx + base1, v2 = int64_t(q2) * e2.dx + base2;
        const int64_t a = std::min(v1, v2) + 1, b = std::max(v1, v2) - 1;
        const int lo = int((a >> 16) + ((a >> 15) & 1)), hi = int((b >> 16) + ((b >> 15) & 1));
        r.span_l_[8 * y] = std::min(lo, hi);
        r.span_r_[8 * y] = std::max(lo, hi);
        r.span_m_[y] = 1;
        q1 += dq1;
        r1 += dr1;
        if (r1 >= e1.den) {
          r1 -= e1.den;
          ++q1;
        }
        q2 += dq2;
        r2 += dr2;
        if (r2 >= e2.den) {
          r2 -= e2.den;
          ++q2;
        }
      }
    }
  }
  void push_fill(int y0, int y1, uint16_t ci) {
    for (int y = y0; y <= y1; ++y)
      for (int k = 0; k < r.span_m_[y]; ++k) {
        int a = std::max(r.span_l_[8 * y + k], 0), b = std::min(r.span_r_[8 * y + k], WINDOW_W - 1);
        if (a <= b) r.rows_[mem_row(y)].push_back({int16_t(a), int16_t(b), 255, 0, ci});
      }
  }
  void background(const int16_t* ix, const int16_t* iy, uint32_t c) { gfx(ix, iy, 4, c); }
  void gfx(const int16_t* ix, const int16_t* iy, int n, uint32_t c) {
    if (n < 3) return;
    const uint16_t ci = index_of(c);
    int vx[8], vy[8];
    for (int i = 0; i < n; ++i) {
      vx[i] = ix[i];
      vy[i] = iy[i];
    }
    // Entirely beside or above/below the recorded rows (visible() keeps a wide margin): the
    // fill spans lie within the vertices' box and the clipper rejects every edge outside the
    // canvas, so nothing would be recorded.
    int minx = vx[0], maxx = vx[0], miny = vy[0], maxy = vy[0];
    for (int i = 1; i < n; ++i) {
      minx = std::min(minx, vx[i]);
      maxx = std::max(maxx, vx[i]);
      miny = std::min(miny, vy[i]);
      maxy = std::max(maxy, vy[i]);
    }
    if (maxx < 0 || minx > WINDOW_W - 1 || maxy < row_lo() || miny > WINDOW_H - 1) return;
    const PolyRec p = make_poly(true, vx, vy, n, c);
    const int y0 = std::max(p.miny, row_lo()), y1 = std::min(p.maxy, WINDOW_H - 1);
    spans(p, y0, y1);
    // Outline pixels that the polygon's own fill covers right after are never seen: drop them.
    const int lo = row_lo();
    auto op = [&](int x0, int x1, int y, int a) {
      if (a == 0) return;  // alpha 0 is a no-op
      if (unsigned(y - y0) <= unsigned(y1 - y0)) {
        const int* sl = &r.span_l_[8 * y];
        const int* sr = &r.span_r_[8 * y];
        for (int k = 0, m = r.span_m_[y]; k < m; ++k)
          if (sl[k] <= x0 && x1 <= sr[k]) return;
      } else if (y < lo || y >= WINDOW_H) {
        return;
      }
      x0 = std::max(x0, 0);
      x1 = std::min(x1, WINDOW_W - 1);
      if (x0 > x1) return;
      r.rows_[mem_row(y)].push_back({int16_t(x0), int16_t(x1), uint8_t(a), 0, ci});
    };
    // A y-major step's two pixels share the row: look its fill span up once.
    auto pair = [&](int x, int a, int xn, int an, int y) {
      if (unsigned(y - y0) > unsigned(y1 - y0) || r.span_m_[y] != 1) {
        op(x, x, y, a);
        op(xn, xn, y, an);
        return;
      }
      const int l = r.span_l_[8 * y], rr = r.span_r_[8 * y];
      std::vector<RowOp>& v = r.rows_[mem_row(y)];
      if (a && (x < l || x > rr) && unsigned(x) < unsigned(WINDOW_W))
        v.push_back({int16_t(x), int16_t(x), uint8_t(a), 0, ci});
      if (an && (xn < l || xn > rr) && unsigned(xn) < unsigned(WINDOW_W))
        v.push_back({int16_t(xn), int16_t(xn), uint8_t(an), 0, ci});
    };
    for (int i = 1; i < n; ++i) gfx_aaline(ix[i - 1], iy[i - 1], ix[i], iy[i], WINDOW_W, WINDOW_H, op, pair);
    gfx_aaline(ix[n - 1], iy[n - 1], ix[0], iy[0], WINDOW_W, WINDOW_H, op, pair);
    push_fill(y0, y1, ci);
  }
  void pg(const int* ix, const int* iy, int n, uint32_t c) {
    if (n < 1) return;
    const uint16_t ci = index_of(c);
    const PolyRec p = make_poly(false, ix, iy, n, c);
    const int y0 = std::max(p.miny, row_lo()), y1 = std::min(p.maxy, WINDOW_H - 1);
    spans(p, y0, y1);
    push_fill(y0, y1, ci);
  }
  void hud() { in_hud = true; }
  void rect(int x0, int y0, int x1, int y1, uint32_t c) {
    x0 = std::max(x0, 0);
    x1 = std::min(x1, WINDOW_W - 1);
    if (x0 > x1) return;
    const uint16_t ci = index_of(c);
    for (int y = std::max(y0, 0); y <= std::min(y1, WINDOW_H - 1); ++y)
      r.rows_[y].push_back({int16_t(x0), int16_t(x1), 255, 0, ci});
  }
};

// Spans of polygon p on canvas row y (its own coordinates), as its primitive would fill them.
// The same crossings as gfx_fill_row_spans / pg_fill_row_spans, from the precomputed edges.
int Renderer::poly_spans(const PolyRec& p, int y, int* l, int* r) const {
  if (p.gfx) {
    int64_t ints[8];
    int k = 0;
    for (int i = 0; i < p.ne; ++i) {
      const Edge& e = p.e[i];
      if ((y >= e.ya && y < e.yb) || (y == p.maxy && y > e.ya && y <= e.yb)) {
        uint32_t num = uint32_t(y - e.ya);
        int64_t q;
        if (num < 32768) {
          // floor(n / den) from a 32-bit reciprocal, corrected by one step: exact for n < 2^31.
          uint32_t n = num << 16;
          uint32_t t = uint32_t((uint64_t(n) * e.inv) >> 32);
          if (uint64_t(t + 1) * e.den <= n) ++t;
          q = t;
        } else {
          q = (int64_t(num) << 16) / int64_t(e.den);
        }
        int64_t v = q * e.dx + int64_t(65536) * e.xa;
        int t = k++;
        while (t > 0 && ints[t - 1] > v) {
          ints[t] = ints[t - 1];
          --t;
        }
        ints[t] = v;
      }
    }
    int m = 0;
    for (int i = 0; i + 1 < k; i += 2) {
      int64_t a = ints[i] + 1, b = ints[i + 1] - 1;
      int lo = int((a >> 16) + ((a >> 15) & 1)), hi = int((b >> 16) + ((b >> 15) & 1));
      l[m] = std::min(lo, hi);
      r[m] = std::max(lo, hi);
      ++m;
    }
    return m;
  }
  if (p.miny == p.maxy) {
    int minx = p.vx[0], maxx = p.vx[0];
    for (int i = 1; i < p.n; ++i) {
      minx = std::min(minx, p.vx[i]);
      maxx = std::max(maxx, p.vx[i]);
    }
    l[0] = minx;
    r[0] = maxx;
    return 1;
  }
  int xs[8], k = 0;
  for (int i = 0; i < p.ne; ++i) {
    const Edge& e = p.e[i];
    if ((y >= e.ya && y < e.yb) || (y == p.maxy && e.yb == p.maxy)) {
      int v = int((int64_t(y - e.ya) * e.dx) / (e.yb - e.ya)) + e.xa;
      int t = k++;
      while (t > 0 && xs[t - 1] > v) {
        xs[t] = xs[t - 1];
        --t;
      }
      xs[t] = v;
    }
  }
  int m = 0;
  for (int i = 0; i + 1 < k; i += 2) {
    l[m] = xs[i];
    r[m] = xs[i + 1];
    ++m;
  }
  // pygame's closing pass: horizontal edges strictly between miny and maxy, after all rows.
  for (int i = 0; i < p.n; ++i) {
    int j = i ? i - 1 : p.n - 1;
    if (p.vy[i] == y && p.vy[j] == y && p.miny < y && y < p.maxy) {
      l[m] = std::min(p.vx[i], p.vx[j]);
      r[m] = std::max(p.vx[i], p.vx[j]);
      ++m;
    }
  }
  return m;
}

// Pixel stores for replay: straight RGB words, or 8-bit indices into a palette whose entries
// 0..kBase-1 are the frame's polygon colours and the rest the row's AA blends (one entry per
// blended pixel, no search; a row needing more falls back to RGB words).
struct Renderer::Px32 {
  uint32_t* buf;
  void clear() { std::fill(buf, buf + WINDOW_W, 0u); }
  void fill(int a, int b, uint32_t c, int) { std::fill(buf + a, buf + b + 1, c); }
  int blend(int x, uint32_t c, int a) {  // 0: palette full, 1: pixel unchanged, 2: changed
    const uint32_t v = blend_pixel(buf[x], c, a);
    if (v == buf[x]) return 1;
    buf[x] = v;
    return 2;
  }
  uint32_t at(int x) const { return buf[x]; }
  uint64_t wide_at(int x) const { return widen(buf[x]); }
};
struct Renderer::Px8 {
  uint8_t* buf;
  uint32_t* pal;
  uint64_t* wide;  // widen(pal[i])
  int next = kBase;
  void clear() { std::memset(buf, 0, WINDOW_W); }  // palette entry 0 is black
  void fill(int a, int b, uint32_t, int ci) {
    // Most spans are short: plain 16-byte stores beat a memset call there; from 256 bytes on
    // (the background's run is the whole row) libc's wider stores win (measured).
    const __m128i v = _mm_set1_epi8(char(ci));
    uint8_t* p = buf + a;
    const int n = b - a + 1;
    if (n < 16) {
      for (int i = 0; i < n; ++i) p[i] = uint8_t(ci);
      return;
    }
    if (n >= 256) {
      std::memset(p, ci, size_t(n));
      return;
    }
    int i = 0;
    for (; i + 64 <= n; i += 64) {  // four stores a turn
      _mm_storeu_si128(reinterpret_cast<__m128i*>(p + i), v);
      _mm_storeu_si128(reinterpret_cast<__m128i*>(p + i + 16), v);
      _mm_storeu_si128(reinterpret_cast<__m128i*>(p + i + 32), v);
      _mm_storeu_si128(reinterpret_cast<__m128i*>(p + i + 48), v);
    }
    for (; i + 16 <= n; i += 16) _mm_storeu_si128(reinterpret_cast<__m128i*>(p + i), v);
    _mm_storeu_si128(reinterpret_cast<__m128i*>(p + n - 16), v);
  }
  int blend(int x, uint32_t c, int a) {
    // blend_pixel on all three 21-bit lanes at once: d + floor((c - d) a / 256) is
    // d + floor((c - d + 256) a / 256) - a, whose lanes stay non-negative and below 2^21.
    constexpr uint64_t k256 = uint64_t(256) | uint64_t(256) << 21 | uint64_t(256) << 42;
    constexpr uint64_t m13 = uint64_t(0x1fff) | uint64_t(0x1fff) << 21 | uint64_t(0x1fff) << 42;
    constexpr uint64_t ones = uint64_t(1) | uint64_t(1) << 21 | uint64_t(1) << 42;
    const uint64_t d = wide[buf[x]];
    const uint64_t t = (widen(c) + k256 - d) * uint64_t(a);
    const uint64_t v = d + (t >> 8 & m13) - ones * uint64_t(a);
    if (v == d) return 1;  // small alphas often change nothing: no entry, no boundary
    if (next > 255) return 0;
    wide[next] = v;
    pal[next] = uint32_t(v & 0xff) | uint32_t(v >> 21 & 0xff) << 8 | uint32_t(v >> 42 & 0xff) << 16;
    buf[x] = uint8_t(next++);
    return 2;
  }
  uint32_t at(int x) const { return pal[buf[x]]; }
  uint64_t wide_at(int x) const { return wide[buf[x]]; }
};

namespace {

// A set of canvas columns covered by opaque writes. Column x is bit x + 64; the padding bits
// around 0..999 start set, so the row ends count as covered (no boundary is marked there) and
// x = -1 or 1000 need no range check.
struct Coverage {
  static constexpr int kOff = 64, kWords = (WINDOW_W + 1 + kOff + 63) / 64;
  uint64_t w[kWords] = {};
  Coverage() {
    w[0] = ~uint64_t(0);
    w[kWords - 1] = ~uint64_t(0) << ((WINDOW_W + kOff) & 63);
  }
  static uint64_t from(int k) { return ~uint64_t(0) << k; }         // bits k..63
  static uint64_t upto(int k) { return ~uint64_t(0) >> (63 - k); }  // bits 0..k
  bool all(int a, int b) const {
    a += kOff;
    b += kOff;
    const int wa = a >> 6, wb = b >> 6;
    if (wa == wb) {
      const uint64_t m = from(a & 63) & upto(b & 63);
      return (w[wa] & m) == m;
    }
    if ((w[wa] & from(a & 63)) != from(a & 63)) return false;
    for (int i = wa + 1; i < wb; ++i)
      if (w[i] != ~uint64_t(0)) return false;
    return (w[wb] & upto(b & 63)) == upto(b & 63);
  }
  void set(int a, int b) {
    a += kOff;
    b += kOff;
    const int wa = a >> 6, wb = b >> 6;
    if (wa == wb) {
      w[wa] |= from(a & 63) & upto(b & 63);
      return;
    }
    w[wa] |= from(a & 63);
    for (int i = wa + 1; i < wb; ++i) w[i] = ~uint64_t(0);
    w[wb] |= upto(b & 63);
  }
  bool bit(int x) const { return w[(x + kOff) >> 6] >> ((x + kOff) & 63) & 1; }  // x in -1..1000
  bool full() const {
    uint64_t a = ~uint64_t(0);
    for (uint64_t v : w) a &= v;
    return a == ~uint64_t(0);
  }
};

}  // namespace

// Replays one row's ops. A backward pass first finds the ops whose pixels all get overwritten by
// later opaque runs (dead: they cannot show), and the colour boundaries that can still show.
// A write of [x0, x1] can only make pixels differ across x0 and x1 + 1, and only if one of the
// two pixels there is not repainted later: marking the output cells holding those boundaries
// leaves every unmarked cell provably uniform.
// No opaque run follows a live blend on its pixel, so the live runs can all be painted first and
// the live blends after them (each list in drawing order): same pixels, and two tight loops
// instead of one whose branches follow the op type.
template <class Px>
bool Renderer::replay_row(int row, Px& px, uint64_t* marks) const {
  const std::vector<RowOp>& ops = rows_[row];
  const int16_t* cell = cell_of_.data();
  auto mark = [&](int b) {
    int j = cell[b];
    marks[j >> 6] |= uint64_t(1) << (j & 63);
  };
  marks[0] = marks[1] = 0;
  const int n = int(ops.size());
  RowOp* runs = live_.data();        // live runs from the end down, pad = boundary flags
  RowOp* blends = live_.data() + n;  // live blends, likewise
  int nr = 0, nb = 0;
  Coverage cov;
  for (int i = n; i-- > 0;) {
    RowOp op = ops[i];
    if (op.a != 255) {
      blends[nb] = op;
      nb += !cov.bit(op.x0);
      continue;
    }
    if (cov.all(op.x0, op.x1)) continue;
    op.pad = uint8_t((cov.bit(op.x0 - 1) && cov.bit(op.x0) ? 0 : 2) | (cov.bit(op.x1) && cov.bit(op.x1 + 1) ? 0 : 4));
    runs[nr++] = op;
    cov.set(op.x0, op.x1);
  }
  if (!cov.full()) px.clear();
  for (int k = nr; k-- > 0;) {
    const RowOp& op = runs[k];
    px.fill(op.x0, op.x1, colors_[op.ci], op.ci);
    if (op.pad & 2) mark(op.x0);
    if (op.pad & 4) mark(op.x1 + 1);
  }
  for (int k = nb; k-- > 0;) {
    const RowOp& op = blends[k];
    const int r = px.blend(op.x0, colors_[op.ci], op.a);
    if (r == 0) return false;
    if (r == 1) continue;
    mark(op.x0);
    mark(op.x0 + 1);
  }
  return true;
}

Renderer::Renderer()
    : canvas_(WINDOW_W, WINDOW_H),
      sx96_(WINDOW_W, STATE_W),
      sy96_(WINDOW_H, STATE_H),
      sx600_(WINDOW_W, VIDEO_W),
      sy400_(WINDOW_H, VIDEO_H),
      tmp_(size_t(WINDOW_H) * VIDEO_W * 3),
      cache_c_(VIDEO_W),
      cache_v_(VIDEO_W),
      rows_(WINDOW_H),
      rowbuf_(WINDOW_W + 16),
      ysum_(VIDEO_W * 3),
      urow_(64),
      rowbuf8_(WINDOW_W + 16),
      pal_(256),
      wide_(256),
      live_(1 << 16) {
  // Cell j covers samples last[j-1] .. last[j]; a colour change between b-1 and b lies in the
  // one cell with last[j-1] < b <= last[j]. Boundaries 0 and 1000 (row ends) map to a spare bit.
  cell_of_.assign(WINDOW_W + 1, STATE_W);
  for (int j = 0; j < STATE_W; ++j)
    for (int b = (j ? sx96_.last[j - 1] : 0) + 1; b <= sx96_.last[j]; ++b) cell_of_[b] = int16_t(j);
  colors_.reserve(1024);
  span_l_.resize(8 * WINDOW_H);
  span_r_.resize(8 * WINDOW_H);
  span_m_.resize(WINDOW_H);
  for (auto& r : rows_) r.reserve(256);
}

void Renderer::draw_canvas(const Scene& sc, bool fast) {
  CanvasBackend b{canvas_, fast};
  draw_frame(b, sc);
}

void Renderer::render_state_pixels_reference(const Scene& sc, uint8_t* out) {
  draw_canvas(sc, false);
  smoothscale_reference(canvas_, out, STATE_W, STATE_H);
}

void Renderer::render_state_pixels_canvas(const Scene& sc, uint8_t* out) {
  draw_canvas(sc, true);
  downscale(sx96_, sy96_, out);
}

void Renderer::render_state_pixels(const Scene& sc, uint8_t* out) {
  for (auto& r : rows_) r.clear();
  colors_.assign(1, 0u);  // entry 0 is black, the canvas' initial fill
  pal_[0] = 0;
  wide_[0] = 0;
  palette_full_ = false;
  RowRecorder rec{*this};
  draw_frame(rec, sc);
  for (int row = 0; row < WINDOW_H; ++row) {
    uint64_t marks[2];
    uint8_t* dst = &tmp_[size_t(row) * STATE_W * 3];
    // Rows with the same ops have the same pixels (the HUD strip is made of such bands).
    const std::vector<RowOp>& ops = rows_[row];
    if (row > 0 && ops.size() == rows_[row - 1].size() &&
        std::memcmp(ops.data(), rows_[row - 1].data(), ops.size() * sizeof(RowOp)) == 0) {
      std::memcpy(dst, dst - STATE_W * 3, STATE_W * 3);
      continue;
    }
    if (2 * rows_[row].size() > live_.size()) live_.resize(2 * rows_[row].size());
    Px8 p8{rowbuf8_.data(), pal_.data(), wide_.data()};
    if (!palette_full_ && replay_row(row, p8, marks)) {
      xpass_row_marked(p8, marks, dst);
    } else {
      Px32 p32{rowbuf_.data()};
      replay_row(row, p32, marks);
      xpass_row_marked(p32, marks, dst);
    }
  }
  ypass(sx96_.n_dst, sy96_, out);
}

void Renderer::render_rgb_array(const Scene& sc, uint8_t* out) {
  draw_canvas(sc, true);
  downscale(sx600_, sy400_, out);
}

// One canvas row through the x pass; uniform sample runs reuse the value last computed for the
// same colour in that output column (the arithmetic depends only on the colour then).
void Renderer::xpass_row(const uint32_t* src, const ShrinkAxis& ax, uint8_t* dst) {
  const int dw = ax.n_dst;
  for (int j = 0; j < dw; ++j) {
    const int lo = j ? ax.full0[j] - 1 : 0, hi = ax.last[j];
    const uint32_t c0 = src[lo];
    bool uniform = true;
    for (int x = lo + 1; x <= hi; ++x) uniform &= src[x] == c0;
    uint32_t v;
    if (uniform && cache_c_[j] == c0) {
      v = cache_v_[j];
    } else {
      v = 0;
      const uint32_t p_in = j ? src[lo] : 0, p_last = src[hi];
      for (int ch = 0; ch < 24; ch += 8) {
        uint32_t sum = 0;
        for (int x = ax.full0[j]; x < ax.full1[j]; ++x) sum += src[x] >> ch & 255;
        v |= shrink_value(sum, p_in >> ch & 255, ax.frac_in[j], p_last >> ch & 255, ax.cnt[j], ax.recip) << ch;
      }
      if (uniform) {
        cache_c_[j] = c0;
        cache_v_[j] = v;
      }
    }
    dst[3 * j] = uint8_t(v);
    dst[3 * j + 1] = uint8_t(v >> 8);
    dst[3 * j + 2] = uint8_t(v >> 16);
  }
}

const uint8_t* Renderer::uniform_row(uint32_t c) {
  UniformRow& u = urow_[(c * 2654435761u) >> 26];
  if (u.c != c) {
    const ShrinkAxis& ax = sx96_;
    for (int j = 0; j < STATE_W; ++j) {
      const uint32_t n = uint32_t(ax.full1[j] - ax.full0[j]);
      for (int ch = 0; ch < 3; ++ch) {
        uint32_t s = c >> (8 * ch) & 255;
        u.v[3 * j + ch] = uint8_t(shrink_value(n * s, j ? s : 0, ax.frac_in[j], s, ax.cnt[j], ax.recip));
      }
    }
    u.c = c;
  }
  return u.v;
}

// Unmarked cells are uniform, and neighbouring unmarked cells share a sample, so a run of them
// has one colour: copy that colour's precomputed x-pass values. Marked cells are summed exactly.
template <class Px>
void Renderer::xpass_row_marked(const Px& src_ref, const uint64_t* marks, uint8_t* dst) {
  // Local copies: the byte stores to dst could alias members, which would reload them per cell.
  const Px src = src_ref;
  const int* const full0 = sx96_.full0.data();
  const int* const full1 = sx96_.full1.data();
  const int* const frac_in = sx96_.frac_in.data();
  const int* const cnt = sx96_.cnt.data();
  const int recip = sx96_.recip;
  const uint64_t m0 = marks[0], m1 = marks[1];
  auto next_marked = [&](int j) {  // first marked cell >= j, or STATE_W
    if (j < 64) {
      const uint64_t m = m0 >> j;
      if (m) return j + __builtin_ctzll(m);
      j = 64;
    }
    const uint64_t m = m1 >> (j - 64);
    return m ? std::min(j + __builtin_ctzll(m), STATE_W) : STATE_W;
  };
  int j = 0;
  while (j < STATE_W) {
    int k = next_marked(j);
    if (k > j) {
      const uint32_t c = src.at(j ? full0[j] - 1 : 0);
      const UniformRow& hit = urow_[(c * 2654435761u) >> 26];
      const uint8_t* u = hit.c == c ? hit.v : uniform_row(c);
      // 16-byte copies may run up to 15 bytes past the run: later cells overwrite them.
      for (int b = 3 * j; b < 3 * k; b += 16)
        _mm_storeu_si128(reinterpret_cast<__m128i*>(dst + b), _mm_loadu_si128(reinterpret_cast<const __m128i*>(u + b)));
      j = k;
      if (j >= STATE_W) break;
    }
    // last[j] == full1[j]: the cell sums [full0, full1), then weighs full0 - 1 and full1.
    const int f0 = full0[j], f1 = full1[j];
    uint64_t sum = 0;
    for (int x = f0; x < f1; ++x) sum += src.wide_at(x);
    const uint32_t p_in = j ? src.at(f0 - 1) : 0, p_last = src.at(f1);
    const int fi = frac_in[j], cn = cnt[j];
    const uint32_t v0 = shrink_value(uint32_t(sum & 0x1fffff), p_in & 255, fi, p_last & 255, cn, recip);
    const uint32_t v1 = shrink_value(uint32_t(sum >> 21 & 0x1fffff), p_in >> 8 & 255, fi, p_last >> 8 & 255, cn, recip);
    const uint32_t v2 = shrink_value(uint32_t(sum >> 42), p_in >> 16 & 255, fi, p_last >> 16 & 255, cn, recip);
    dst[3 * j] = uint8_t(v0);
    dst[3 * j + 1] = uint8_t(v1);
    dst[3 * j + 2] = uint8_t(v2);
    ++j;
  }
}

// The y pass, 8 values at a time in 16-bit lanes as pygame's SSE code does: (a * b) >> 16 is
// pmulhuw, and the final cap at 255 is packuswb (recip <= 32768 keeps lanes non-negative).
void Renderer::ypass(int dw, const ShrinkAxis& ay, uint8_t* out) {
  const int dh = ay.n_dst;
  const int n = dw * 3;  // 288 or 1800: multiples of 8
  const __m128i zero = _mm_setzero_si128();
  const __m128i recip = _mm_set1_epi16(int16_t(ay.recip));
  auto load8 = [&](const uint8_t* p) {
    return _mm_unpacklo_epi8(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(p)), zero);
  };
  for (int i = 0; i < dh; ++i) {
    uint8_t* o = out + size_t(i) * n;
    const uint8_t* in = i ? &tmp_[size_t(ay.full0[i] - 1) * n] : nullptr;
    const uint8_t* last = &tmp_[size_t(ay.last[i]) * n];
    const int f0 = ay.full0[i], f1 = ay.full1[i];
    const __m128i fin = _mm_set1_epi16(int16_t(ay.frac_in[i])), cnt = _mm_set1_epi16(int16_t(ay.cnt[i]));
    int k = 0;
    for (; k + 16 <= n; k += 16) {  // two 8-lane halves per 16 source bytes
      __m128i lo = zero, hi = zero;
      auto add16 = [&](const uint8_t* p) {
        const __m128i b = _mm_loadu_si128(reinterpret_cast<const __m128i*>(p));
        lo = _mm_add_epi16(lo, _mm_unpacklo_epi8(b, zero));
        hi = _mm_add_epi16(hi, _mm_unpackhi_epi8(b, zero));
      };
      if (in) {
        lo = _mm_mulhi_epu16(_mm_slli_epi16(load8(in + k), 2), fin);
        hi = _mm_mulhi_epu16(_mm_slli_epi16(load8(in + k + 8), 2), fin);
      }
      for (int y = f0; y < f1; ++y) add16(&tmp_[size_t(y) * n + k]);
      lo = _mm_add_epi16(lo, _mm_mulhi_epu16(_mm_slli_epi16(load8(last + k), 2), cnt));
      hi = _mm_add_epi16(hi, _mm_mulhi_epu16(_mm_slli_epi16(load8(last + k + 8), 2), cnt));
      _mm_storeu_si128(reinterpret_cast<__m128i*>(o + k),
                       _mm_packus_epi16(_mm_mulhi_epu16(lo, recip), _mm_mulhi_epu16(hi, recip)));
    }
    for (; k < n; k += 8) {
      __m128i acc = in ? _mm_mulhi_epu16(_mm_slli_epi16(load8(in + k), 2), fin) : zero;
      for (int y = f0; y < f1; ++y) acc = _mm_add_epi16(acc, load8(&tmp_[size_t(y) * n + k]));
      acc = _mm_add_epi16(acc, _mm_mulhi_epu16(_mm_slli_epi16(load8(last + k), 2), cnt));
      const __m128i v = _mm_mulhi_epu16(acc, recip);
      _mm_storel_epi64(reinterpret_cast<__m128i*>(o + k), _mm_packus_epi16(v, v));
    }
  }
}

void Renderer::downscale(const ShrinkAxis& ax, const ShrinkAxis& ay, uint8_t* out) {
  std::fill(cache_c_.begin(), cache_c_.begin() + ax.n_dst, 0xffffffffu);
  for (int r = 0; r < canvas_.h; ++r) xpass_row(canvas_.mem_row(r), ax, &tmp_[size_t(r) * ax.n_dst * 3]);
  ypass(ax.n_dst, ay, out);
}

}  // namespace car_racing
