// The fast renderer: the 96x96 observation without building the canvas (renderer.h says how),
// bit-identical to the reference renderer.
#include <emmintrin.h>

#include <algorithm>
#include <cstring>

#include "render/frame.h"
#include "render/renderer.h"

namespace car_racing {

namespace {

// Channels spread to bits 0, 21, 42: sums of up to 8000 samples add without carries.
inline uint64_t widen(uint32_t c) {
  return (c & 0xff) | uint64_t(c >> 8 & 0xff) << 21 | uint64_t(c >> 16 & 0xff) << 42;
}
inline uint32_t narrow(uint64_t v) {  // widen's inverse for lanes below 256
  return uint32_t(v & 0xff) | uint32_t(v >> 21 & 0xff) << 8 | uint32_t(v >> 42 & 0xff) << 16;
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
      e.inv = recip32(e.den);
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
  // n = q den + r for 0 <= n < 2^32 (a crossing's numerator), through the edge's reciprocal below 2^31.
  static void divmod(int64_t n, const Edge& e, uint32_t& q, uint32_t& r) {
    q = n < (int64_t(1) << 31) ? div31(uint32_t(n), e.den, e.inv) : uint32_t(n / e.den);
    r = uint32_t(n - int64_t(q) * e.den);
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
      uint32_t q1, r1, q2, r2, dq1, dr1, dq2, dr2;
      divmod(int64_t(65536) * (y - e1.ya), e1, q1, r1);
      divmod(int64_t(65536) * (y - e2.ya), e2, q2, r2);
      divmod(65536, e1, dq1, dr1);
      divmod(65536, e2, dq2, dr2);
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
  void gfx(const int16_t* ix, const int16_t* iy, int n, uint32_t c, bool repeats = false) {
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
    // A polygon clear of the canvas edges (its AA pixels reach one pixel beyond the vertices'
    // box, rows miny..maxy + 1) is recorded by integer arithmetic on differences of its vertices
    // only: translated by whole pixels it gives the same ops, translated. So a repeated shape
    // (the grass squares: ~2/3 of the reset frame's ops) is recorded at most twice per frame:
    // its ops are kept from its second sighting on, so that shapes seen once (most grass squares
    // at full zoom) cost no copy.
    if (repeats && !in_hud && minx >= 1 && maxx <= WINDOW_W - 2 && miny - 1 >= row_lo() && maxy + 1 <= WINDOW_H - 1) {
      Shape* s = find_shape(vx, vy, n);
      if (s && s->nrows > 0) return replay_shape(*s, vx[0], vy[0], ci);
      if (!s) {
        r.shapes_.push_back(shape_key(vx, vy, n));
        return record_gfx(ix, iy, vx, vy, n, c, ci);
      }
      auto& snap = r.shape_snap_;
      snap.clear();
      for (int y = miny - 1; y <= maxy + 1; ++y) snap.push_back(uint32_t(r.rows_[mem_row(y)].size()));
      record_gfx(ix, iy, vx, vy, n, c, ci);
      return capture_shape(*s, vx[0], vy[0], miny - 1, maxy + 1);
    }
    record_gfx(ix, iy, vx, vy, n, c, ci);
  }
  static Shape shape_key(const int* vx, const int* vy, int n) {
    Shape s;
    s.n = n;
    s.nrows = 0;  // ops not kept yet
    for (int i = 0; i < n; ++i) {
      s.dx[i] = vx[i] - vx[0];
      s.dy[i] = vy[i] - vy[0];
    }
    return s;
  }
  Shape* find_shape(const int* vx, const int* vy, int n) const {
    for (Shape& s : r.shapes_) {
      if (s.n != n) continue;
      int i = 1;
      while (i < n && s.dx[i] == vx[i] - vx[0] && s.dy[i] == vy[i] - vy[0]) ++i;
      if (i == n) return &s;
    }
    return nullptr;
  }
  void replay_shape(const Shape& s, int x0, int y0, uint16_t ci) {
    uint32_t at = s.ops_at;
    for (int k = 0; k < s.nrows; ++k) {
      const uint32_t end = r.shape_row_end_[s.rows_at + uint32_t(k)];
      if (at == end) continue;
      std::vector<RowOp>& row = r.rows_[mem_row(y0 + s.ry0 + k)];
      for (; at < end; ++at) {
        const RowOp& o = r.shape_ops_[at];
        row.push_back({int16_t(o.x0 + x0), int16_t(o.x1 + x0), o.a, 0, ci});
      }
    }
  }
  // The ops record_gfx just added on canvas rows ya..yb (shape_snap_: the rows' sizes before).
  void capture_shape(Shape& s, int x0, int y0, int ya, int yb) {
    s.ry0 = ya - y0;
    s.nrows = yb - ya + 1;
    s.ops_at = uint32_t(r.shape_ops_.size());
    s.rows_at = uint32_t(r.shape_row_end_.size());
    for (int y = ya; y <= yb; ++y) {
      const std::vector<RowOp>& row = r.rows_[mem_row(y)];
      for (size_t i = r.shape_snap_[size_t(y - ya)]; i < row.size(); ++i) {
        RowOp o = row[i];
        o.x0 = int16_t(o.x0 - x0);
        o.x1 = int16_t(o.x1 - x0);
        r.shape_ops_.push_back(o);
      }
      r.shape_row_end_.push_back(uint32_t(r.shape_ops_.size()));
    }
  }
  void record_gfx(const int16_t* ix, const int16_t* iy, const int* vx, const int* vy, int n, uint32_t c, uint16_t ci) {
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
    // An x-major step's two pixels share the column, on rows y and yn = y + 1: with one fill span
    // on each row (the usual case inside the polygon's rows) the test is two comparisons a row.
    // The rows change only every few steps: their spans are looked up once per row pair.
    int xp_y = -1 << 30, xp_l = 0, xp_r = 0, xp_ln = 0, xp_rn = 0;
    bool xp_fast = false;
    std::vector<RowOp>*xp_row = nullptr, *xp_rown = nullptr;
    auto xpair = [&](int x, int a, int an, int y, int yn) {
      if (y != xp_y) {
        xp_y = y;
        xp_fast = unsigned(y - y0) < unsigned(y1 - y0) && r.span_m_[y] == 1 && r.span_m_[yn] == 1;
        if (xp_fast) {
          xp_l = r.span_l_[8 * y], xp_r = r.span_r_[8 * y];
          xp_ln = r.span_l_[8 * yn], xp_rn = r.span_r_[8 * yn];
          xp_row = &r.rows_[mem_row(y)], xp_rown = &r.rows_[mem_row(yn)];
        }
      }
      if (!xp_fast || unsigned(x) >= unsigned(WINDOW_W)) {
        op(x, x, y, a);
        op(x, x, yn, an);
        return;
      }
      if (a && (x < xp_l || x > xp_r)) xp_row->push_back({int16_t(x), int16_t(x), uint8_t(a), 0, ci});
      if (an && (x < xp_ln || x > xp_rn)) xp_rown->push_back({int16_t(x), int16_t(x), uint8_t(an), 0, ci});
    };
    for (int i = 1; i < n; ++i) gfx_aaline(ix[i - 1], iy[i - 1], ix[i], iy[i], WINDOW_W, WINDOW_H, op, pair, xpair, lo);
    gfx_aaline(ix[n - 1], iy[n - 1], ix[0], iy[0], WINDOW_W, WINDOW_H, op, pair, xpair, lo);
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
          q = div31(num << 16, e.den, e.inv);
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
  int blend(int x, uint32_t c, int, int a) {  // 0: palette full, 1: pixel unchanged, 2: changed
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
  uint64_t* wide;  // the palette, channels spread as by widen()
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
  int blend(int x, uint32_t, int ci, int a) {
    // blend_pixel on all three 21-bit lanes at once: d + floor((c - d) a / 256) is
    // d + floor((c - d + 256) a / 256) - a, whose lanes stay non-negative and below 2^21.
    constexpr uint64_t k256 = uint64_t(256) | uint64_t(256) << 21 | uint64_t(256) << 42;
    constexpr uint64_t m13 = uint64_t(0x1fff) | uint64_t(0x1fff) << 21 | uint64_t(0x1fff) << 42;
    constexpr uint64_t ones = uint64_t(1) | uint64_t(1) << 21 | uint64_t(1) << 42;
    const uint64_t d = wide[buf[x]];
    const uint64_t t = (wide[ci] + k256 - d) * uint64_t(a);  // ci < kBase here: a polygon colour
    const uint64_t v = d + (t >> 8 & m13) - ones * uint64_t(a);
    if (v == d) return 1;  // small alphas often change nothing: no entry, no boundary
    if (next > 255) return 0;
    wide[next] = v;  // the x-pass reads blends through wide only: at() packs them on demand
    buf[x] = uint8_t(next++);
    return 2;
  }
  uint32_t at(int x) const { return narrow(wide[buf[x]]); }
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
// Marks are bytes (0x80 = marked), a store each, packed into the x-pass's bit masks at the end.
template <class Px>
bool Renderer::replay_row(int row, Px& px, uint64_t* marks) const {
  const std::vector<RowOp>& ops = rows_[row];
  const int16_t* cell = cell_of_.data();
  alignas(16) uint8_t m8[kMarkBytes] = {};
  auto mark = [&](int b) { m8[cell[b]] = 0x80; };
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
    const int r = px.blend(op.x0, colors_[op.ci], op.ci, op.a);
    if (r == 0) return false;
    if (r == 1) continue;
    mark(op.x0);
    mark(op.x0 + 1);
  }
  uint64_t w[kMarkBytes / 16];
  for (int i = 0; i < kMarkBytes / 16; ++i)
    w[i] = uint32_t(_mm_movemask_epi8(_mm_load_si128(reinterpret_cast<const __m128i*>(m8 + 16 * i))));
  marks[0] = w[0] | w[1] << 16 | w[2] << 32 | w[3] << 48;
  marks[1] = w[4] | w[5] << 16 | w[6] << 32;  // bit 32: cell 96, the row ends' spare
  return true;
}

void Renderer::render_state_pixels(const Scene& sc, uint8_t* out) {
  for (auto& r : rows_) r.clear();
  shapes_.clear();
  shape_ops_.clear();
  shape_row_end_.clear();
  colors_.assign(1, 0u);  // entry 0 is black, the canvas' initial fill
  wide_[0] = 0;
  palette_full_ = false;
  RowRecorder rec{*this};
  frame::draw_frame(rec, sc);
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
    Px8 p8{rowbuf8_.data(), wide_.data()};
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

const uint8_t* Renderer::uniform_row(uint32_t c) {
  UniformRow& u = urow_[(c * 2654435761u) >> 26];
  if (u.c != c) {
    uniform_values(sx96_, c, u.v);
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
    // 1000 -> 96 gives every cell 9 or 10 whole samples (ShrinkAxis): unrolled, the sum is two
    // instructions a sample instead of a loop's seven.
    uint64_t sum = src.wide_at(f0) + src.wide_at(f0 + 1) + src.wide_at(f0 + 2) + src.wide_at(f0 + 3) +
                   src.wide_at(f0 + 4) + src.wide_at(f0 + 5) + src.wide_at(f0 + 6) + src.wide_at(f0 + 7) +
                   src.wide_at(f0 + 8);
    if (f1 - f0 == 10) sum += src.wide_at(f0 + 9);
    const uint64_t p_in = j ? src.wide_at(f0 - 1) : 0, p_last = src.wide_at(f1);
    const int fi = frac_in[j], cn = cnt[j];
    const uint32_t v0 = shrink_value(uint32_t(sum & 0x1fffff), p_in & 255, fi, p_last & 255, cn, recip);
    const uint32_t v1 =
        shrink_value(uint32_t(sum >> 21 & 0x1fffff), p_in >> 21 & 255, fi, p_last >> 21 & 255, cn, recip);
    const uint32_t v2 = shrink_value(uint32_t(sum >> 42), p_in >> 42 & 255, fi, p_last >> 42 & 255, cn, recip);
    dst[3 * j] = uint8_t(v0);
    dst[3 * j + 1] = uint8_t(v1);
    dst[3 * j + 2] = uint8_t(v2);
    ++j;
  }
}

}  // namespace car_racing
