// The canvas through pygame's smoothscale shrink, exactly: an x pass per row, then the y pass
// (which the fast renderer shares after its own x pass).
#include <emmintrin.h>

#include <algorithm>

#include "render/renderer.h"

namespace car_racing {

// The x pass of one cell exactly (pygame's arithmetic, channel by channel).
static uint32_t xpass_cell(const uint32_t* src, const ShrinkAxis& ax, int j) {
  const uint32_t p_in = j ? src[ax.full0[j] - 1] : 0, p_last = src[ax.last[j]];
  uint32_t v = 0;
  for (int ch = 0; ch < 24; ch += 8) {
    uint32_t sum = 0;
    for (int x = ax.full0[j]; x < ax.full1[j]; ++x) sum += src[x] >> ch & 255;
    v |= shrink_value(sum, p_in >> ch & 255, ax.frac_in[j], p_last >> ch & 255, ax.cnt[j], ax.recip) << ch;
  }
  return v;
}

// The x pass of a row of one colour c, every cell (xrow_ caches these by colour).
const uint8_t* Renderer::uniform_xrow(const ShrinkAxis& ax, uint32_t c) {
  if (xrow_axis_ != &ax) {
    for (auto& u : xrow_) u.c = 0xffffffffu;
    xrow_axis_ = &ax;
  }
  // Four slots per colour (a frame has a dozen colours; one slot each let two of them evict each
  // other row after row); a miss takes the next slot in turn.
  const size_t h = ((c * 2654435761u) >> 27) & ~size_t(3);
  for (size_t k = h; k < h + 4; ++k)
    if (xrow_[k].c == c) return xrow_[k].v.data();
  XRow& u = xrow_[h + (xrow_next_++ & 3)];
  u.v.resize(size_t(ax.n_dst) * 3 + 16);  // padded for 16-byte copies
  uniform_values(ax, c, u.v.data());
  u.c = c;
  return u.v.data();
}

void Renderer::uniform_values(const ShrinkAxis& ax, uint32_t c, uint8_t* v) {
  for (int j = 0; j < ax.n_dst; ++j) {
    const uint32_t n = uint32_t(ax.full1[j] - ax.full0[j]);
    for (int ch = 0; ch < 3; ++ch) {
      const uint32_t s = c >> (8 * ch) & 255;
      v[3 * j + ch] = uint8_t(shrink_value(n * s, j ? s : 0, ax.frac_in[j], s, ax.cnt[j], ax.recip));
    }
  }
}

// One canvas row through the x pass. A cell whose samples (j ? full0 - 1 : 0 .. last) all have one
// colour has that colour's uniform value, so the row is split at its colour changes: the cells
// inside a run of one colour are copied from that colour's uniform row, and only the cells that
// straddle a change are summed. (Per cell, 1000 -> 600, this was 69 % of an rgb_array frame.)
void Renderer::xpass_row(const uint32_t* src, const ShrinkAxis& ax, uint8_t* dst) {
  const int n = ax.n_src, dw = ax.n_dst;
  // The first cell whose samples start at or after x, and the first whose samples end at or after x.
  if (int(xcell_lo_.size()) != n + 1 || xcell_axis_ != &ax) {
    xcell_lo_.assign(size_t(n) + 1, int16_t(dw));
    xcell_hi_.assign(size_t(n) + 1, int16_t(dw));
    for (int j = 0, xl = 0, xh = 0; j < dw; ++j) {  // both ends grow with j
      for (const int lo = j ? ax.full0[j] - 1 : 0; xl <= lo; ++xl) xcell_lo_[xl] = int16_t(j);
      for (; xh <= ax.last[j]; ++xh) xcell_hi_[xh] = int16_t(j);
    }
    xcell_axis_ = &ax;
  }
  auto put = [&](int j, uint32_t v) {
    dst[3 * j] = uint8_t(v);
    dst[3 * j + 1] = uint8_t(v >> 8);
    dst[3 * j + 2] = uint8_t(v >> 16);
  };
  int j = 0;
  auto segment = [&](int s, int e) {  // samples s..e-1 have one colour
    const int a = std::max(j, int(xcell_lo_[s])), b = xcell_hi_[e];
    for (; j < a; ++j) put(j, xpass_cell(src, ax, j));  // these straddle the change at s
    if (b > a) {
      const uint8_t* u = uniform_xrow(ax, src[s]);
      // 16-byte copies may run up to 15 bytes past the run: later cells overwrite them.
      for (int k = 3 * a; k < 3 * b; k += 16)
        _mm_storeu_si128(reinterpret_cast<__m128i*>(dst + k), _mm_loadu_si128(reinterpret_cast<const __m128i*>(u + k)));
      j = b;
    }
  };
  // The colour changes, four samples at a time: bit i of m says src[x + i] != src[x + i - 1].
  int s = 0, x = 1;
  for (; x + 4 <= n; x += 4) {
    const __m128i eq = _mm_cmpeq_epi32(_mm_loadu_si128(reinterpret_cast<const __m128i*>(src + x)),
                                       _mm_loadu_si128(reinterpret_cast<const __m128i*>(src + x - 1)));
    for (int m = ~_mm_movemask_ps(_mm_castsi128_ps(eq)) & 15; m; m &= m - 1) {
      const int c = x + __builtin_ctz(unsigned(m));
      segment(s, c);
      s = c;
    }
  }
  for (; x < n; ++x)
    if (src[x] != src[x - 1]) {
      segment(s, x);
      s = x;
    }
  segment(s, n);
  for (; j < dw; ++j) put(j, xpass_cell(src, ax, j));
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
  for (int r = 0; r < canvas_.h; ++r) xpass_row(canvas_.mem_row(r), ax, &tmp_[size_t(r) * ax.n_dst * 3]);
  ypass(ax.n_dst, ay, out);
}

}  // namespace car_racing
