// Micro-benchmarks of the renderer on seed 0's recorded track (Google Benchmark): the reference
// oracle and the fast path, in the reset frame (the whole track), the zoom-in ramp of the first
// second and at full zoom, and the 600x400 rgb_array view.
#include <benchmark/benchmark.h>

#include <cmath>

#include "render/bench/ref_scene.h"
#include "render/renderer.h"

using namespace car_racing;

namespace {

// Car placed near track point i, heading roughly along the track (a typical full-zoom frame).
// The small heading offset matters: with the heading exactly along a straight, road edges are
// exactly vertical on screen and many rows repeat, which flatters the fast path.
void place_on_track(test::RefScene& rs, size_t i) {
  const auto& tp = rs.track["track"][i % rs.track["track"].size()];
  double a = double(tp[1]) + 0.05 * std::sin(0.7 * double(i)), x = double(tp[2]) + std::cos(0.3 * double(i)),
         y = double(tp[3]);
  Scene& sc = rs.scene;
  sc.car.hull = test::make_xf(x, y, a);
  sc.car.hull_angle = float(a);
  sc.car.hull_x = float(x);
  sc.car.hull_y = float(y);
  for (int k = 0; k < 4; ++k) sc.car.wheel[k] = test::make_xf(x, y, a);
}

enum class Zoom { Reset, Ramp, Full };
enum class Path { Reference, Fast, RgbArray };

void BM_Render(benchmark::State& st, Zoom zoom, Path path) {
  auto rs = test::load_reset_scene(0);
  Renderer r;
  std::vector<uint8_t> out(path == Path::RgbArray ? 400 * 600 * 3 : 96 * 96 * 3);
  int i = 0;
  for (auto _ : st) {
    if (zoom != Zoom::Reset) {  // the reset frame: the recorded scene as it is (t = 0.02, the whole track)
      rs->scene.t = zoom == Zoom::Ramp ? 0.02 * (1 + i % 49) : 1.0 + 0.02 * i;
      place_on_track(*rs, size_t(i++));
    }
    if (path == Path::Reference)
      r.render_state_pixels_reference(rs->scene, out.data());
    else if (path == Path::Fast)
      r.render_state_pixels(rs->scene, out.data());
    else
      r.render_rgb_array(rs->scene, out.data());
    benchmark::DoNotOptimize(out.data());
  }
  st.counters["frames_per_s"] = benchmark::Counter(static_cast<double>(st.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK_CAPTURE(BM_Render, reference_zoom_ramp, Zoom::Ramp, Path::Reference)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Render, reference_full_zoom, Zoom::Full, Path::Reference)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Render, fast_reset_frame, Zoom::Reset, Path::Fast)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_Render, fast_zoom_ramp, Zoom::Ramp, Path::Fast)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_Render, fast_full_zoom, Zoom::Full, Path::Fast)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_Render, rgb_array_full_zoom, Zoom::Full, Path::RgbArray)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
