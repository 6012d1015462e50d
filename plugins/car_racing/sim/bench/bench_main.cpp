// Micro-benchmarks of CarRacingSim without rendering (Google Benchmark; whole-env figures come
// from `runner bench car_racing`). The step benchmark also counts operator-new calls in the step
// loop: the simulation promises no heap allocation per step.
#include <benchmark/benchmark.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "sim/car_racing_sim.h"

// GCC 12 pairs the inlined replacement operator new with free() and warns (a false positive for
// replaced global operators that both use malloc/free).
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"

static std::atomic<long> g_news{0};
void* operator new(std::size_t n) {
  g_news.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace {

car_racing::SimOptions no_time_limit() {
  car_racing::SimOptions opts;
  opts.time_limit = false;
  return opts;
}

// Episodes of up to 1000 steps with a varying open-loop action (gas, steering, braking); the
// resets between episodes are excluded from the timing.
void BM_SimStepStateOnly(benchmark::State& st) {
  car_racing::CarRacingSim sim(no_time_limit());
  std::array<float, car_racing::STATE_DIM> state{};
  uint64_t seed = 0;
  sim.reset(seed++);
  int k = 0;
  long news = 0;
  for (auto _ : st) {
    const float steer = (k / 100) % 2 ? 0.4f : -0.3f;
    const float gas = k % 300 < 200 ? 0.8f : 0.0f;
    const float brake = k % 300 >= 250 ? 0.5f : 0.0f;
    const long n0 = g_news.load(std::memory_order_relaxed);
    const auto r = sim.step(steer, gas, brake);
    sim.state(state);
    news += g_news.load(std::memory_order_relaxed) - n0;
    benchmark::DoNotOptimize(state.data());
    if (r.terminated || ++k == 1000) {
      st.PauseTiming();
      sim.reset(seed++);
      k = 0;
      st.ResumeTiming();
    }
  }
  st.counters["steps_per_s"] = benchmark::Counter(static_cast<double>(st.iterations()), benchmark::Counter::kIsRate);
  st.counters["heap_allocs_per_step"] = static_cast<double>(news) / static_cast<double>(st.iterations());
}
BENCHMARK(BM_SimStepStateOnly)->MinTime(2.0);

// reset(seed): track generation, Box2D bodies and fixtures, the first physics step.
void BM_SimResetStateOnly(benchmark::State& st) {
  car_racing::CarRacingSim sim(no_time_limit());
  uint64_t seed = 0;
  for (auto _ : st) sim.reset(seed++);
  st.counters["resets_per_s"] = benchmark::Counter(static_cast<double>(st.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_SimResetStateOnly)->Unit(benchmark::kMillisecond)->MinTime(2.0);

}  // namespace

BENCHMARK_MAIN();
