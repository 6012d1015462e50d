// EnvPool's CarRacing timed like `runner bench car_racing --envs 1 --threads 1`: the same
// 1024-action bank (mt19937_64(12345), low + (high - low) u, cycled), 20 warm-up steps, then
// --steps timed steps with a reset whenever the episode ends, then --resets timed resets.
// Pixels: every step and reset also makes the 96x96 observation (EnvPool's WriteState does);
// state: EnvPool's frame is not rendered at all (envpool_render = false).
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <random>
#include <string>
#include <vector>

#include "car_racing_env.h"

bool envpool_render = true;

namespace {

struct Bench : box2d::CarRacingBox2dEnv {
  Bench() : CarRacingBox2dEnv(1000, 0.95f) {}
  bool done() const { return done_; }
};

double cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
}

[[noreturn]] void usage() {
  std::fprintf(stderr,
               "usage: envpool_car_racing_bench [--obs pixels|state] [--actions drive|uniform] [--steps N] [--resets "
               "N] [--seed S]\n");
  std::exit(2);
}

}  // namespace

int main(int argc, char** argv) {
  std::string obs = "pixels", actions = "drive";
  long steps = 20000, resets = 200;
  unsigned long seed = 0;
  for (int i = 1; i < argc; ++i) {
    if (i + 1 >= argc) usage();
    const std::string k = argv[i], v = argv[++i];
    if (k == "--obs" && (v == "pixels" || v == "state"))
      obs = v;
    else if (k == "--actions" && (v == "drive" || v == "uniform"))
      actions = v;
    else if (k == "--steps")
      steps = std::atol(v.c_str());
    else if (k == "--resets")
      resets = std::atol(v.c_str());
    else if (k == "--seed")
      seed = std::strtoul(v.c_str(), nullptr, 10);
    else
      usage();
  }
  if (steps < 1 || resets < 1) usage();
  envpool_render = obs == "pixels";
  // runner bench's boxes: drive is car_racing's typical_action_box(), uniform its action space.
  const float low[3] = {-1.0f, actions == "drive" ? 0.5f : 0.0f, 0.0f};
  const float high[3] = {1.0f, 1.0f, actions == "drive" ? 0.1f : 1.0f};
  std::vector<float> bank(1024 * 3);
  std::mt19937_64 rng(12345);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  for (size_t i = 0; i < bank.size(); ++i) bank[i] = low[i % 3] + (high[i % 3] - low[i % 3]) * u(rng);

  Bench env;
  std::mt19937 gen(static_cast<std::mt19937::result_type>(seed));
  auto reset = [&] {
    env.CarRacingReset(&gen);
    if (envpool_render) env.CreateImageArray();
  };
  auto step = [&](long t) {
    const float* a = &bank[size_t(t % 1024) * 3];
    env.CarRacingStep(&gen, a[0], a[1], a[2]);
    if (envpool_render) env.CreateImageArray();
    if (env.done()) reset();
  };
  using clock = std::chrono::steady_clock;
  reset();
  for (long t = 0; t < 20; ++t) step(t);
  auto t0 = clock::now();
  double c0 = cpu_seconds();
  for (long t = 0; t < steps; ++t) step(t);
  const double step_s = std::chrono::duration<double>(clock::now() - t0).count(), step_cpu = cpu_seconds() - c0;
  t0 = clock::now();
  c0 = cpu_seconds();
  for (long r = 0; r < resets; ++r) reset();
  const double reset_s = std::chrono::duration<double>(clock::now() - t0).count(), reset_cpu = cpu_seconds() - c0;
  std::printf(
      "{\"env\":\"envpool_car_racing\",\"obs\":\"%s\",\"actions\":\"%s\",\"steps\":%ld,\"steps_per_s\":%.1f,"
      "\"steps_per_cpu_s\":%.1f,\"resets\":%ld,\"reset_ms\":%.4f,\"reset_cpu_ms\":%.4f}\n",
      obs.c_str(), actions.c_str(), steps, double(steps) / step_s, double(steps) / step_cpu, resets,
      1000.0 * reset_s / double(resets), 1000.0 * reset_cpu / double(resets));
  return 0;
}
