// CarRacing-v3 observation renderer (spec §8, §9). Not thread-safe: one Renderer per env.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "render/raster.h"
#include "render/scene.h"

namespace car_racing {

// The HUD score string of gymnasium after 1.3.0: f"{reward:04.0f}" (spec §8.9).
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

 private:
  void draw_canvas(const Scene& scene, bool fast);
  void draw_hud(const Scene& scene);
  void downscale(const ShrinkAxis& ax, const ShrinkAxis& ay, uint8_t* out);

  Canvas canvas_;
  ShrinkAxis sx96_, sy96_, sx600_, sy400_;
  std::vector<uint8_t> tmp_;        // x-pass result, canvas rows x dst width x 3
  std::vector<uint32_t> cache_c_;   // per output column: last uniform colour seen
  std::vector<uint32_t> cache_v_;   // ... and its x-pass value (packed RGB)
};

}  // namespace car_racing
