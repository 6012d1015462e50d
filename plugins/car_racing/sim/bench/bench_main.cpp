// State-only throughput of CarRacingSim (no rendering): prints one JSON line.
// Counts operator-new calls inside the step loop to check "no heap allocation per step".
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <new>

#include "sim/car_racing_sim.h"

static std::atomic<long> g_news{0};
void* operator new(std::size_t n) {
  g_news.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

int main(int argc, char** argv) {
  using clock = std::chrono::steady_clock;
  const int n_steps = argc > 1 ? std::atoi(argv[1]) : 200000;
  const int n_resets = argc > 2 ? std::atoi(argv[2]) : 1000;
  car_racing::SimOptions opts;
  opts.time_limit = false;
  car_racing::CarRacingSim sim(opts);
  std::array<float, car_racing::STATE_DIM> state{};
  double checksum = 0;

  // Steps: episodes of 1000 steps with a varying open-loop action (gas, steering, braking).
  uint64_t seed = 0;
  sim.reset(seed++);
  long news_in_steps = 0;
  double step_time = 0;
  int done = 0;
  while (done < n_steps) {
    const long news0 = g_news.load();
    const auto t0 = clock::now();
    for (int k = 0; k < 1000 && done < n_steps; ++k, ++done) {
      const float steer = (k / 100) % 2 ? 0.4f : -0.3f;
      const float gas = k % 300 < 200 ? 0.8f : 0.0f;
      const float brake = k % 300 >= 250 ? 0.5f : 0.0f;
      const auto r = sim.step(steer, gas, brake);
      sim.state(state);
      checksum += state[0] + r.reward;
      if (r.terminated) break;
    }
    step_time += std::chrono::duration<double>(clock::now() - t0).count();
    news_in_steps += g_news.load() - news0;
    sim.reset(seed++);
  }

  const auto t1 = clock::now();
  for (int i = 0; i < n_resets; ++i) sim.reset(seed++);
  const double reset_time = std::chrono::duration<double>(clock::now() - t1).count();

  std::printf(
      "{\"steps\": %d, \"steps_per_s\": %.0f, \"resets\": %d, \"resets_per_s\": %.0f, \"reset_ms\": %.4f, "
      "\"heap_allocs_in_step_loops\": %ld, \"checksum\": %.6g}\n",
      done, done / step_time, n_resets, n_resets / reset_time, 1000.0 * reset_time / n_resets, news_in_steps, checksum);
  return 0;
}
