// The renderer's state and the HUD's score string; the drawing is in reference_renderer.cpp and
// fast_renderer.cpp, the shrink in downscale.cpp.
#include "render/renderer.h"

#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>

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

Renderer::Renderer()
    : canvas_(WINDOW_W, WINDOW_H),
      sx96_(WINDOW_W, STATE_W),
      sy96_(WINDOW_H, STATE_H),
      sx600_(WINDOW_W, VIDEO_W),
      sy400_(WINDOW_H, VIDEO_H),
      tmp_(size_t(WINDOW_H) * VIDEO_W * 3 + 16),  // the x passes' 16-byte copies may run 15 bytes past a row
      xrow_(32),
      rows_(WINDOW_H),
      rowbuf_(WINDOW_W + 16),
      ysum_(VIDEO_W * 3),
      urow_(64),
      rowbuf8_(WINDOW_W + 16),
      wide_(256),
      live_(1 << 16) {
  // Cell j covers samples last[j-1] .. last[j]; a colour change between b-1 and b lies in the
  // one cell with last[j-1] < b <= last[j]. Boundaries 0 and 1000 (row ends) map to a spare bit.
  // xpass_row_marked sums 9 whole samples a cell, then a 10th where there is one.
  for (int j = 0; j < STATE_W; ++j)
    if (const int n = sx96_.full1[j] - sx96_.full0[j]; n != 9 && n != 10)
      throw std::logic_error("car_racing renderer: a 96-wide output cell spans " + std::to_string(n) +
                             " whole samples");
  cell_of_.assign(WINDOW_W + 1, STATE_W);
  for (int j = 0; j < STATE_W; ++j)
    for (int b = (j ? sx96_.last[j - 1] : 0) + 1; b <= sx96_.last[j]; ++b) cell_of_[b] = int16_t(j);
  colors_.reserve(1024);
  span_l_.resize(8 * WINDOW_H);
  span_r_.resize(8 * WINDOW_H);
  span_m_.resize(WINDOW_H);
  for (auto& r : rows_) r.reserve(256);
}

}  // namespace car_racing
