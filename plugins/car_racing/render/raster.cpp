#include "render/raster.h"

#include <algorithm>
#include <cmath>

namespace car_racing {

Rotation::Rotation(double a) {
  const double two_pi = 2.0 * M_PI;
  a = std::fmod(a, two_pi);
  if (a < 0) a += two_pi;
  const double eps = 1e-6;
  if (std::fmod(a + eps, M_PI_2) < 2 * eps) {
    int k = int((a + eps) / M_PI_2);
    quadrant = k == 4 ? 0 : k;
  } else {
    s = std::sin(a);
    c = std::cos(a);
  }
}

// C's (int) of a double; out of range values behave like x86 cvttsd2si (INT_MIN).
static int32_t c_int(double v) {
  if (!(v > -2147483649.0 && v < 2147483648.0)) return INT32_MIN;
  return int32_t(v);
}
static int32_t c_int(float v) {
  if (!(v > -2147483649.0f && v < 2147483648.0f)) return INT32_MIN;
  return int32_t(v);
}

int pg_coord(double v) { return c_int(v); }

// SDL_gfx _clipLine / _clipEncode on the surface clip rect; intermediate values are Sint16.
bool gfx_clip_line(int& x1, int& y1, int& x2, int& y2, int w, int h) {
  const int left = 0, right = w - 1, top = 0, bottom = h - 1;
  auto encode = [&](int x, int y) {
    int code = 0;
    if (x < left)
      code |= 1;
    else if (x > right)
      code |= 2;
    if (y < top)
      code |= 8;
    else if (y > bottom)
      code |= 4;
    return code;
  };
  auto s16 = [](int32_t v) { return int(int16_t(uint16_t(uint32_t(v)))); };
  for (;;) {
    int code1 = encode(x1, y1), code2 = encode(x2, y2);
    if (!(code1 | code2)) return true;
    if (code1 & code2) return false;
    if (code1 == 0) {
      std::swap(x1, x2);
      std::swap(y1, y2);
      std::swap(code1, code2);
    }
    float m = 1.0f;
    if (x2 != x1) m = float(y2 - y1) / float(x2 - x1);
    if (code1 & 1) {
      y1 = s16(y1 + s16(c_int(float(left - x1) * m)));
      x1 = left;
    } else if (code1 & 2) {
      y1 = s16(y1 + s16(c_int(float(right - x1) * m)));
      x1 = right;
    } else if (code1 & 4) {
      if (x2 != x1) x1 = s16(x1 + s16(c_int(float(bottom - y1) / m)));
      y1 = bottom;
    } else if (code1 & 8) {
      if (x2 != x1) x1 = s16(x1 + s16(c_int(float(top - y1) / m)));
      y1 = top;
    }
  }
}

void gfx_aapolygon(Canvas& cv, const int16_t* vx, const int16_t* vy, int n, uint32_t c) {
  if (n < 3) return;
  auto op = [&](int x0, int x1, int y, int a) {
    if (y < 0 || y >= cv.h) return;
    x0 = std::max(x0, 0);
    x1 = std::min(x1, cv.w - 1);
    uint32_t* r = cv.row(y);
    for (int x = x0; x <= x1; ++x) r[x] = blend_pixel(r[x], c, a);
  };
  for (int i = 1; i < n; ++i) gfx_aaline(vx[i - 1], vy[i - 1], vx[i], vy[i], cv.w, cv.h, op);
  gfx_aaline(vx[n - 1], vy[n - 1], vx[0], vy[0], cv.w, cv.h, op);
}

int gfx_fill_row_spans(const int16_t* vx, const int16_t* vy, int n, int miny, int maxy, int y, int* left, int* right) {
  int64_t ints[16];
  int k = 0;
  for (int i = 0; i < n; ++i) {
    int j = i ? i - 1 : n - 1;
    int ya = vy[j], yb = vy[i], xa, xb;
    if (ya < yb) {
      xa = vx[j];
      xb = vx[i];
    } else if (ya > yb) {
      ya = vy[i];
      yb = vy[j];
      xa = vx[i];
      xb = vx[j];
    } else {
      continue;
    }
    if ((y >= ya && y < yb) || (y == maxy && y > ya && y <= yb)) {
      // Both operands are non-negative; a 32-bit division gives the same quotient, faster.
      uint32_t num = uint32_t(y - ya), den = uint32_t(yb - ya);
      int64_t q = num < 32768 ? int64_t((num << 16) / den) : (int64_t(num) << 16) / int64_t(den);
      int64_t v = q * (xb - xa) + int64_t(65536) * xa;
      int p = k++;
      while (p > 0 && ints[p - 1] > v) {
        ints[p] = ints[p - 1];
        --p;
      }
      ints[p] = v;
    }
  }
  (void)miny;
  int m = 0;
  for (int i = 0; i + 1 < k; i += 2) {
    int64_t a = ints[i] + 1, b = ints[i + 1] - 1;
    int l = int((a >> 16) + ((a >> 15) & 1)), r = int((b >> 16) + ((b >> 15) & 1));
    left[m] = std::min(l, r);
    right[m] = std::max(l, r);
    ++m;
  }
  return m;
}

void gfx_filled_polygon(Canvas& cv, const int16_t* vx, const int16_t* vy, int n, uint32_t c) {
  if (n < 3 || n > 16) return;
  int miny = vy[0], maxy = vy[0];
  for (int i = 1; i < n; ++i) {
    miny = std::min<int>(miny, vy[i]);
    maxy = std::max<int>(maxy, vy[i]);
  }
  int l[8], r[8];
  // Rows outside the canvas only produce clipped-away hlines.
  for (int y = std::max(miny, 0); y <= std::min(maxy, cv.h - 1); ++y) {
    int m = gfx_fill_row_spans(vx, vy, n, miny, maxy, y, l, r);
    uint32_t* row = cv.row(y);
    for (int i = 0; i < m; ++i) {
      int a = std::max(l[i], 0), b = std::min(r[i], cv.w - 1);
      if (a <= b) std::fill(row + a, row + b + 1, c);
    }
  }
}

static void hline_clip(Canvas& cv, int x0, int x1, int y, uint32_t c) {
  if (y < 0 || y >= cv.h) return;
  if (x0 > x1) std::swap(x0, x1);
  x0 = std::max(x0, 0);
  x1 = std::min(x1, cv.w - 1);
  if (x0 > x1) return;
  uint32_t* row = cv.row(y);
  std::fill(row + x0, row + x1 + 1, c);
}

int pg_fill_row_spans(const int* vx, const int* vy, int n, int maxy, int y, int* left, int* right) {
  int xs[16];
  int k = 0;
  for (int i = 0; i < n; ++i) {
    int j = i ? i - 1 : n - 1;
    int ya = vy[j], yb = vy[i], xa, xb;
    if (ya < yb) {
      xa = vx[j];
      xb = vx[i];
    } else if (ya > yb) {
      ya = vy[i];
      yb = vy[j];
      xa = vx[i];
      xb = vx[j];
    } else {
      continue;
    }
    if ((y >= ya && y < yb) || (y == maxy && yb == maxy)) {
      int v = int((int64_t(y - ya) * (xb - xa)) / (yb - ya)) + xa;
      int p = k++;
      while (p > 0 && xs[p - 1] > v) {
        xs[p] = xs[p - 1];
        --p;
      }
      xs[p] = v;
    }
  }
  int m = 0;
  for (int i = 0; i + 1 < k; i += 2) {
    left[m] = xs[i];
    right[m] = xs[i + 1];
    ++m;
  }
  return m;
}

void pg_polygon(Canvas& cv, const int* vx, const int* vy, int n, uint32_t c) {
  if (n < 1 || n > 16) return;
  int miny = vy[0], maxy = vy[0];
  for (int i = 1; i < n; ++i) {
    miny = std::min(miny, vy[i]);
    maxy = std::max(maxy, vy[i]);
  }
  if (miny == maxy) {
    int minx = vx[0], maxx = vx[0];
    for (int i = 1; i < n; ++i) {
      minx = std::min(minx, vx[i]);
      maxx = std::max(maxx, vx[i]);
    }
    hline_clip(cv, minx, maxx, miny, c);
    return;
  }
  int l[8], r[8];
  for (int y = std::max(miny, 0); y <= std::min(maxy, cv.h - 1); ++y) {
    int m = pg_fill_row_spans(vx, vy, n, maxy, y, l, r);
    for (int i = 0; i < m; ++i) hline_clip(cv, l[i], r[i], y, c);
  }
  // pygame draws the horizontal edges strictly between miny and maxy last.
  for (int i = 0; i < n; ++i) {
    int j = i ? i - 1 : n - 1;
    int y = vy[i];
    if (miny < y && vy[j] == y && y < maxy) hline_clip(cv, vx[i], vx[j], y, c);
  }
}

ShrinkAxis::ShrinkAxis(int ns, int nd) : n_src(ns), n_dst(nd) {
  const int one = 0x4000;
  const int space = (one * ns) / nd;
  recip = 0x40000000 / space;
  full0.assign(nd, 0);
  full1.assign(nd, 0);
  last.assign(nd, 0);
  cnt.assign(nd, 0);
  frac_in.assign(nd, 0);
  int counter = space, k = 0, start = 0;
  for (int s = 0; s < ns && k < nd; ++s) {
    if (counter > one) {
      counter -= one;
    } else {
      int frac = one - counter;
      full0[k] = start;
      full1[k] = s;
      last[k] = s;
      cnt[k] = counter;
      if (k + 1 < nd) frac_in[k + 1] = frac;
      ++k;
      start = s + 1;
      counter = space - frac;
    }
  }
}

// One axis of the SSE shrink on a strided byte sequence (docs/car_racing.md §11.11, literally).
static void shrink_line(const uint8_t* src, int ns, int sstride, uint8_t* dst, int nd, int dstride) {
  const int one = 0x4000;
  const int space = (one * ns) / nd;
  const int recip = 0x40000000 / space;
  int counter = space, k = 0;
  uint32_t acc = 0;
  for (int i = 0; i < ns && k < nd; ++i) {
    uint32_t s = src[size_t(i) * sstride];
    if (counter > one) {
      acc = (acc + s) & 0xffff;
      counter -= one;
    } else {
      int frac = one - counter;
      uint32_t out = (((4 * s * uint32_t(counter)) >> 16) + acc) & 0xffff;
      acc = (4 * s * uint32_t(frac)) >> 16;
      dst[size_t(k++) * dstride] = uint8_t(std::min<uint32_t>((out * uint32_t(recip)) >> 16, 255));
      counter = space - frac;
    }
  }
}

void smoothscale_reference(const Canvas& cv, uint8_t* out, int dw, int dh) {
  std::vector<uint8_t> src(size_t(cv.w) * cv.h * 3), tmp(size_t(dw) * cv.h * 3);
  for (int r = 0; r < cv.h; ++r)
    for (int x = 0; x < cv.w; ++x)
      for (int ch = 0; ch < 3; ++ch) src[(size_t(r) * cv.w + x) * 3 + ch] = uint8_t(cv.mem_row(r)[x] >> (8 * ch));
  for (int r = 0; r < cv.h; ++r)
    for (int ch = 0; ch < 3; ++ch)
      shrink_line(&src[size_t(r) * cv.w * 3 + ch], cv.w, 3, &tmp[size_t(r) * dw * 3 + ch], dw, 3);
  for (int x = 0; x < dw; ++x)
    for (int ch = 0; ch < 3; ++ch)
      shrink_line(&tmp[size_t(x) * 3 + ch], cv.h, dw * 3, &out[size_t(x) * 3 + ch], dh, dw * 3);
}

}  // namespace car_racing
