// CarRacing-v3 observation renderer (docs/car_racing.md §11, §12). Not thread-safe: one Renderer per env.
//
// Two implementations of the same pixels, drawing the same primitives (render/frame.h's draw_frame):
// - the oracle (reference_renderer.cpp) draws the 1000x800 canvas literally with the pygame/SDL_gfx rasterisers of
//   raster.h and smoothscales it; it is what the tests compare with Gymnasium's frames;
// - the fast path (render_state_pixels, fast_renderer.cpp) never builds the canvas. Every primitive is recorded
//   as per-row pixel operations in drawing order (opaque runs, single blended AA pixels), with
//   the fill spans resolved at record time. Each row is then replayed into a 1000-byte palette
//   row that stays in L1, after a backward pass that drops what later opaque runs paint over,
//   and is downscaled at once: output cells that no colour boundary crosses are provably
//   uniform and take precomputed per-colour values, the others are summed exactly. Tests check
//   it bit-identical to the oracle on the recorded and on randomised scenes.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "constants.h"
#include "render/raster.h"
#include "render/scene.h"

namespace car_racing {

// The HUD score string of gymnasium after 1.3.0: f"{reward:04.0f}" (docs/car_racing.md §11.8).
std::string score_string(double reward);

class Renderer {
 public:
  Renderer();

  // 96x96x3 RGB observation, row-major (obs[y][x][c]). Fast path, bit-identical to the reference.
  void render_state_pixels(const Scene& scene, uint8_t* out);
  // 400x600x3 RGB (render_mode "rgb_array"); skid particles are not drawn.
  void render_rgb_array(const Scene& scene, uint8_t* out);

  // The oracle: full 1000x800 canvas drawn literally, literal smoothscale. Slow; for tests.
  void render_state_pixels_reference(const Scene& scene, uint8_t* out);

  // The 1000x800 canvas of the last frame, after flip and HUD (memory row 0 = top of screen).
  const Canvas& canvas() const { return canvas_; }

  // The full-canvas variant of the fast path (skips the black clear, table-driven
  // downscale): the canvas_ it leaves is the one render_rgb_array scales; for tests.
  void render_state_pixels_canvas(const Scene& scene, uint8_t* out);

 private:
  struct Edge {  // a non-horizontal polygon edge with ya < yb, in the order the fill walks them
    int ya, yb, xa, dx;
    uint32_t den, inv;  // yb - ya and floor(2^32 / den)
  };
  struct PolyRec {
    bool gfx;  // gfxdraw fill or pygame fill
    int n, ne, miny, maxy;
    int vx[8], vy[8];
    Edge e[8];
    uint32_t c;
  };
  struct RowOp {  // pixels x0..x1 blended with alpha a (255 = opaque run; blends have x0 == x1)
    int16_t x0, x1;
    uint8_t a, pad;
    uint16_t ci;  // colour: colors_[ci]; also the 8-bit palette index when ci < kBase
  };

  static constexpr int kBase = 64;        // palette entries for polygon colours, the rest for blends
  static constexpr int kMarkBytes = 112;  // replay marks: cells 0..95, the spare 96, padding
  struct Px32;
  struct Px8;
  struct RowRecorder;

  void draw_canvas(const Scene& scene, bool fast);
  void downscale(const ShrinkAxis& ax, const ShrinkAxis& ay, uint8_t* out);
  void xpass_row(const uint32_t* src, const ShrinkAxis& ax, uint8_t* dst);
  template <class Px>
  void xpass_row_marked(const Px& src, const uint64_t* marks, uint8_t* dst);
  void ypass(int dw, const ShrinkAxis& ay, uint8_t* out);
  int poly_spans(const PolyRec& p, int y, int* l, int* r) const;
  template <class Px>
  bool replay_row(int row, Px& px, uint64_t* marks) const;

  Canvas canvas_;
  ShrinkAxis sx96_, sy96_, sx600_, sy400_;
  std::vector<uint8_t> tmp_;  // x-pass result, canvas rows x dst width x 3
  struct XRow {               // xpass_row: the x pass of a row of one colour, per cached colour
    uint32_t c = 0xffffffffu;
    std::vector<uint8_t> v;
  };
  std::vector<XRow> xrow_;
  const ShrinkAxis* xrow_axis_ = nullptr;  // the axis xrow_ holds rows of
  unsigned xrow_next_ = 0;
  std::vector<int16_t> xcell_lo_, xcell_hi_;
  const ShrinkAxis* xcell_axis_ = nullptr;
  const uint8_t* uniform_xrow(const ShrinkAxis& ax, uint32_t c);
  // The x pass of a row of one colour c on axis ax: n_dst RGB values.
  static void uniform_values(const ShrinkAxis& ax, uint32_t c, uint8_t* v);
  std::vector<int> span_l_, span_r_;  // fast path scratch: one polygon's fill spans per row
  std::vector<uint8_t> span_m_;
  std::vector<std::vector<RowOp>> rows_;  // fast path: pixel ops per canvas memory row
  std::vector<uint32_t> rowbuf_;
  std::vector<int16_t> cell_of_;  // fast path: output cell of a colour boundary (96 = none)
  std::vector<uint16_t> ysum_;
  struct UniformRow {  // x-pass output of a row of one colour, per cached colour
    uint32_t c = 0xffffffffu;
    uint8_t v[STATE_W * 3 + 16];  // padded for 16-byte copies
  };
  std::vector<UniformRow> urow_;
  const uint8_t* uniform_row(uint32_t c);
  std::vector<uint8_t> rowbuf8_;
  std::vector<uint64_t> wide_;    // fast path palette: frame colours, then the row's blends (widened)
  std::vector<uint32_t> colors_;  // fast path: this frame's polygon colours
  bool palette_full_ = false;
  mutable std::vector<RowOp> live_;  // replay scratch: the row's live runs and blends
  struct Shape {                     // a recorded polygon's ops relative to its first vertex
    int n, ry0, nrows;               // vertices; first canvas row offset, row count (0: ops not kept)
    int dx[8], dy[8];                // vertices minus vertex 0
    uint32_t ops_at, rows_at;        // its first op in shape_ops_, first row in shape_row_end_
  };
  std::vector<Shape> shapes_;            // fast path: this frame's repeated shapes
  std::vector<RowOp> shape_ops_;         // ... their ops, x relative to vertex 0, row by row
  std::vector<uint32_t> shape_row_end_;  // ... the end of each row's ops in shape_ops_
  std::vector<uint32_t> shape_snap_;     // scratch: row sizes before a recording
};

}  // namespace car_racing
