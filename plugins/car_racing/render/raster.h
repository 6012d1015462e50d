// pygame / SDL_gfx rasterisers and smoothscale, copied rule for rule (docs/car_racing.md §11.3, §11.9-§11.11).
// Every quirk here is deliberate: the observation must match the Python env pixel for pixel.
#pragma once
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace car_racing {

// Pixels packed as R | G << 8 | B << 16 (the top byte is unused and kept 0).
inline constexpr uint32_t rgb(int r, int g, int b) {
  return uint32_t(r & 255) | uint32_t(g & 255) << 8 | uint32_t(b & 255) << 16;
}

// floor(n / d) for 0 <= n < 2^31, d >= 1, through the reciprocal r = floor(2^32 / d) (2^32 - 1 for
// d = 1): floor(n r / 2^32) is floor(n / d) or one less, and one compare corrects it. The many
// small polygons of a frame divide per edge and per span segment; a multiply is cheaper than a
// divide, and the reciprocals of the usual edge heights come from a table.
inline constexpr int kRecipTable = 1024;
inline constexpr auto kRecip = [] {
  struct T {
    uint32_t v[kRecipTable];
  } t{};
  t.v[0] = 0;
  for (uint64_t d = 1; d < kRecipTable; ++d) t.v[d] = uint32_t((uint64_t(1) << 32) / d - (d == 1));
  return t;
}();
inline uint32_t recip32(uint32_t d) {
  return d < uint32_t(kRecipTable) ? kRecip.v[d] : uint32_t((uint64_t(1) << 32) / d);
}
inline uint32_t div31(uint32_t n, uint32_t d, uint32_t r) {
  uint32_t q = uint32_t((uint64_t(n) * r) >> 32);
  if (uint64_t(q + 1) * d <= n) ++q;
  return q;
}

// A w x h canvas. With `flipped`, row y is stored at h-1-y: drawing the scene in pre-flip
// coordinates into a flipped canvas is exactly pygame's draw-then-flip (docs/car_racing.md §11.5) without a copy.
struct Canvas {
  int w = 0, h = 0;
  bool flipped = false;
  std::vector<uint32_t> px;

  Canvas() = default;
  Canvas(int w_, int h_) : w(w_), h(h_), px(size_t(w_) * h_, 0) {}
  uint32_t* row(int y) { return px.data() + size_t(flipped ? h - 1 - y : y) * w; }
  const uint32_t* row(int y) const { return px.data() + size_t(flipped ? h - 1 - y : y) * w; }
  // Memory row (after any flip); this is what smoothscale reads.
  const uint32_t* mem_row(int r) const { return px.data() + size_t(r) * w; }
  void clear(uint32_t c) { std::fill(px.begin(), px.end(), c); }
};

// pygame Vector2.rotate_rad: the angle is normalised to [0, 2pi) and multiples of pi/2 are exact.
struct Rotation {
  int quadrant = -1;  // 0..3 for an exact quarter turn, -1 for the general case
  double s = 0, c = 1;
  explicit Rotation(double a);
  void apply(double x, double y, double& ox, double& oy) const {
    switch (quadrant) {
      case 0:
        ox = x;
        oy = y;
        return;
      case 1:
        ox = -y;
        oy = x;
        return;
      case 2:
        ox = -x;
        oy = -y;
        return;
      case 3:
        ox = y;
        oy = -x;
        return;
      default:
        ox = c * x - s * y;
        oy = s * x + c * y;
        return;
    }
  }
};

// gfxdraw goes through PyNumber_Long (exact truncation) and a cast to Sint16 (wrap). The cast
// to int64 truncates as trunc() does wherever it is defined (inline: every vertex of a frame).
inline int16_t gfx_coord(double v) {
  const int64_t i = v > -9.2e18 && v < 9.2e18 ? int64_t(v) : 0;
  return int16_t(uint16_t(uint64_t(i)));
}
// pygame.draw.polygon converts with (int).
int pg_coord(double v);

// One pixel op of the AA outline; `a` = 255 means an opaque store.
inline uint32_t blend_pixel(uint32_t d, uint32_t c, int a) {
  if (a == 255) return c;
  uint32_t out = 0;
  for (int sh = 0; sh < 24; sh += 8) {
    int dc = int(d >> sh & 255), cc = int(c >> sh & 255);
    dc += (cc - dc) * a >> 8;  // arithmetic shift = floor, as SDL_gfx's int math on x86
    out |= uint32_t(dc) << sh;
  }
  return out;
}

// SDL_gfx _aalineColor(..., draw_endpoint = 0) after its Cohen-Sutherland clip, reported as pixel
// ops: opaque runs (a = 255, x0..x1 on row y) and single blended pixels (x0 == x1). Unclipped to
// the canvas otherwise (the caller skips pixels outside). Defined below.

// gfxdraw.aapolygon / gfxdraw.filled_polygon / pygame.draw.polygon (2.1.2 integer variant).
void gfx_aapolygon(Canvas& cv, const int16_t* vx, const int16_t* vy, int n, uint32_t c);
void gfx_filled_polygon(Canvas& cv, const int16_t* vx, const int16_t* vy, int n, uint32_t c);
void pg_polygon(Canvas& cv, const int* vx, const int* vy, int n, uint32_t c);

// SDL_gfx fill spans for one row (sorted pairs, not clipped); returns the number of spans.
int gfx_fill_row_spans(const int16_t* vx, const int16_t* vy, int n, int miny, int maxy, int y, int* left, int* right);

// pygame.draw.polygon scanline spans for one row (miny < maxy; without the final horizontal-edge
// pass, which the caller draws after all rows of the polygon).
int pg_fill_row_spans(const int* vx, const int* vy, int n, int maxy, int y, int* left, int* right);

// Straightforward smoothscale (SSE 14-bit rules), whole canvas -> dw x dh RGB bytes.
void smoothscale_reference(const Canvas& cv, uint8_t* out, int dw, int dh);

// Per-axis constants of the smoothscale shrink: which samples feed which output.
struct ShrinkAxis {
  int n_src = 0, n_dst = 0, recip = 0;
  // Output k = sum of samples [full0[k], full1[k]) + (4 s[first-1] frac_in[k]) >> 16 (k > 0)
  // + (4 s[last[k]] cnt[k]) >> 16, times recip >> 16, capped at 255.
  std::vector<int> full0, full1, last, cnt, frac_in;
  ShrinkAxis() = default;
  ShrinkAxis(int n_src, int n_dst);
};

// One output value of the shrink from its parts (the formula above), as pygame's SSE code computes it.
inline uint32_t shrink_value(uint32_t sum, uint32_t s_in, int frac_in, uint32_t s_last, int cnt, int recip) {
  uint32_t out = (((4 * s_last * uint32_t(cnt)) >> 16) + ((4 * s_in * uint32_t(frac_in)) >> 16) + sum) & 0xffff;
  return std::min<uint32_t>((out * uint32_t(recip)) >> 16, 255);
}

// Clip the 16.16 / float quirks of the SDL_gfx line clipper exactly; false when nothing remains.
bool gfx_clip_line(int& x1, int& y1, int& x2, int& y2, int w, int h);

// The same with the two pixels of a step reported together: for a y-major step (same row)
// pair(x, a, xn, an, y) stands for op(x, x, y, a) then op(xn, xn, y, an); for an x-major step (same
// column, rows y and yn) xpair(x, a, an, y, yn) stands for op(x, x, y, a) then op(x, x, yn, an).
// Steps whose pixels all lie on rows below y_lo may be left out (a caller that drops those rows:
// the fast renderer's HUD band); the accumulator jumps over them, so the rest are the same.
template <class Sink, class Pair, class XPair>
void gfx_aaline(int x1, int y1, int x2, int y2, int w, int h, Sink&& op, Pair&& pair, XPair&& xpair, int y_lo = 0);

template <class Sink, class Pair>
void gfx_aaline(int x1, int y1, int x2, int y2, int w, int h, Sink&& op, Pair&& pair) {
  gfx_aaline(x1, y1, x2, y2, w, h, op, pair, [&](int x, int a, int an, int y, int yn) {
    op(x, x, y, a);
    op(x, x, yn, an);
  });
}

template <class Sink>
void gfx_aaline(int x1, int y1, int x2, int y2, int w, int h, Sink&& op) {
  gfx_aaline(x1, y1, x2, y2, w, h, op, [&](int x, int a, int xn, int an, int y) {
    op(x, x, y, a);
    op(xn, xn, y, an);
  });
}

template <class Sink, class Pair, class XPair>
void gfx_aaline(int x1, int y1, int x2, int y2, int w, int h, Sink&& op, Pair&& pair, XPair&& xpair, int y_lo) {
  // Both ends on the canvas (most lines): the clipper would return them unchanged.
  const bool inside = unsigned(x1) < unsigned(w) && unsigned(x2) < unsigned(w) && unsigned(y1) < unsigned(h) &&
                      unsigned(y2) < unsigned(h);
  if (!inside && !gfx_clip_line(x1, y1, x2, y2, w, h)) return;
  int xx0 = x1, yy0 = y1, xx1 = x2, yy1 = y2;
  if (yy0 > yy1) {
    int t = yy0;
    yy0 = yy1;
    yy1 = t;
    t = xx0;
    xx0 = xx1;
    xx1 = t;
  }
  int dx = xx1 - xx0, dy = yy1 - yy0;
  int xdir = 1;
  if (dx < 0) {
    xdir = -1;
    dx = -dx;
  }
  if (dx == 0) {
    if (dy > 0) {
      for (int y = std::max(yy0, y_lo); y <= yy0 + dy; ++y) op(x1, x1, y, 255);
    } else {
      op(x1, x1, y1, 255);
    }
    return;
  }
  if (dy == 0) {
    int a = xx0, b = xx0 + xdir * dx;
    if (a > b) {
      int t = a;
      a = b;
      b = t;
    }
    op(a, b, y1, 255);
    return;
  }
  uint32_t acc = 0;
  op(x1, x1, y1, 255);  // SDL_gfx plots the (clipped, maybe swapped) first endpoint, not the top one
  if (dy > dx) {
    uint32_t adj = div31(uint32_t(dx) << 16, uint32_t(dy), recip32(uint32_t(dy))) << 16;  // dx < 2^15 on the canvas
    int x = xx0, xn = xx0 + xdir, k = dy - 1;
    // Step i (1-based) is on row yy0 + i with acc = i adj mod 2^32 and floor(i adj / 2^32) wraps.
    if (const int skip = std::min(y_lo - yy0 - 1, k); skip > 0) {
      const uint64_t t = uint64_t(skip) * adj;
      acc = uint32_t(t);
      x += xdir * int(t >> 32);
      xn = x + xdir;
      yy0 += skip;
      k -= skip;
    }
    for (; k > 0; --k) {
      uint32_t old = acc;
      acc += adj;
      if (acc <= old) {
        x = xn;
        xn += xdir;
      }
      yy0 += 1;
      int wgt = int(acc >> 24);
      pair(x, (255 * (255 - wgt)) >> 8, xn, (255 * wgt) >> 8, yy0);
    }
  } else {
    uint32_t adj = div31(uint32_t(dy) << 16, uint32_t(dx), recip32(uint32_t(dx))) << 16;
    int y = yy0, yn = yy0 + 1, k = dx - 1;
    // Step i's rows are yy0 + floor(i adj / 2^32) and the next one: both below y_lo while that
    // floor is below rows = y_lo - yy0 - 1, i.e. for i < rows 2^32 / adj. adj = 0 (dx == dy): the
    // unchanged accumulator counts as a wrap, so every step moves down a row.
    if (const int rows = y_lo - yy0 - 1; rows > 0) {
      const uint64_t lim = uint64_t(rows) << 32;
      const int skip = int(std::min<uint64_t>(adj ? (lim + adj - 1) / adj - 1 : uint64_t(rows - 1), uint64_t(k)));
      const uint64_t t = uint64_t(skip) * adj;
      acc = uint32_t(t);
      y += adj ? int(t >> 32) : skip;
      yn = y + 1;
      xx0 += xdir * skip;
      k -= skip;
    }
    for (; k > 0; --k) {
      uint32_t old = acc;
      acc += adj;
      if (acc <= old) {
        y = yn;
        yn += 1;
      }
      xx0 += xdir;
      int wgt = int(acc >> 24);
      xpair(xx0, (255 * (255 - wgt)) >> 8, (255 * wgt) >> 8, y, yn);
    }
  }
}

}  // namespace car_racing
