// The reference renderer: every primitive drawn literally onto the 1000x800 canvas (the oracle
// the tests compare with Gymnasium's frames, and the canvas the rgb_array view scales).
#include <algorithm>

#include "render/frame.h"
#include "render/renderer.h"

namespace car_racing {

namespace {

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
  void gfx(const int16_t* ix, const int16_t* iy, int n, uint32_t c, bool = false) {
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

}  // namespace

void Renderer::draw_canvas(const Scene& sc, bool fast) {
  CanvasBackend b{canvas_, fast};
  frame::draw_frame(b, sc);
}

void Renderer::render_state_pixels_reference(const Scene& sc, uint8_t* out) {
  draw_canvas(sc, false);
  smoothscale_reference(canvas_, out, STATE_W, STATE_H);
}

void Renderer::render_state_pixels_canvas(const Scene& sc, uint8_t* out) {
  draw_canvas(sc, true);
  downscale(sx96_, sy96_, out);
}

void Renderer::render_rgb_array(const Scene& sc, uint8_t* out) {
  draw_canvas(sc, true);
  downscale(sx600_, sy400_, out);
}

}  // namespace car_racing
