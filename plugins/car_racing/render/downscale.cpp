// The canvas through pygame's smoothscale shrink, exactly: an x pass per row, then the y pass
// (which the fast renderer shares after its own x pass).
#include <emmintrin.h>

#include <algorithm>

#include "render/renderer.h"

namespace car_racing {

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
