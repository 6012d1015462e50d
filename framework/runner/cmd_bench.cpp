// runner bench ENV [--obs PART] [--envs N] [--threads T] [--steps K]: throughput of an
// environment through the VecEnv the learners use, one JSON object per configuration on stdout:
//   steps_per_s             env steps per second, all copies together (autoresets included)
//   steps_per_s_per_thread  steps_per_s / min(threads, envs)
//   resets_per_s, reset_ms  seeded resets per second, and per-thread time of one reset
//   steps_per_cpu_s         steps per second of process CPU time: the per-core figure that stays
//                           meaningful when other processes share the cores
// Without --obs, --envs, --threads it sweeps {pixels, state} x {1 env 1 thread, 2 envs 2 threads}
// (the parts the env has). Actions are uniform in the action space (fixed seed), except for the
// per-env sampling boxes below, e.g. car_racing gets gas bias so the car drives instead of idling.
#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <iostream>
#include <nlohmann/json.hpp>
#include <random>
#include <thread>

#include "commands.h"
#include "il/env.h"
#include "il/stage.h"
#include "il/vec_env.h"
#include "tool_env.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

struct BenchOptions {
  std::string env;
  std::vector<std::string> obs;
  int envs = 0, threads = 0;
  int64_t steps = 20000, resets = 200;
  uint64_t seed = 0;
  std::vector<std::string> params;
  std::vector<float> action_low, action_high;
} g_opt;

double cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

// Sampling boxes that make random actions meaningful for an env (continuous actions only).
void default_action_box(const std::string& env, const il::ActionSpace& space, std::vector<float>& lo,
                        std::vector<float>& hi) {
  if (env == "car_racing" && !space.discrete) {  // [steer, gas, brake]: drive, brake lightly
    lo = {-1.0f, 0.5f, 0.0f};
    hi = {1.0f, 1.0f, 0.1f};
  }
}

// A fixed bank of random actions per copy, replayed cyclically: no random draws in the timed loop.
std::vector<float> action_bank(const il::ActionSpace& space, int envs, int len) {
  std::mt19937_64 rng(12345);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  const auto dim = static_cast<std::size_t>(space.dim());
  std::vector<float> lo = g_opt.action_low, hi = g_opt.action_high;
  if (lo.empty() && hi.empty()) default_action_box(g_opt.env, space, lo, hi);
  std::vector<float> bank(static_cast<std::size_t>(len) * envs * dim);
  for (std::size_t i = 0; i < bank.size(); ++i) {
    const auto d = static_cast<int64_t>(i % dim);
    if (space.discrete) {
      bank[i] = static_cast<float>(
          std::min<int64_t>(space.n - 1, static_cast<int64_t>(u(rng) * static_cast<float>(space.n))));
    } else {
      float l = lo.empty() ? space.box.low_at(d) : lo[d], h = hi.empty() ? space.box.high_at(d) : hi[d];
      bank[i] = l + (h - l) * u(rng);
    }
  }
  return bank;
}

json bench_one(il::EnvFactory& factory, const std::string& part, int envs, int threads) {
  using clock = std::chrono::steady_clock;
  il::VecEnv vec(factory, envs, threads, {part});
  const auto dim = static_cast<std::size_t>(vec.action_space().dim());
  const int bank_len = 1024;
  std::vector<float> bank = action_bank(vec.action_space(), envs, bank_len);
  const std::size_t stride = static_cast<std::size_t>(envs) * dim;
  auto actions = [&](int64_t t) { return std::span<const float>(bank.data() + (t % bank_len) * stride, stride); };

  vec.reset(g_opt.seed);
  for (int t = 0; t < 20; ++t) vec.step(actions(t));  // warm caches and buffers
  vec.take_finished();
  const int64_t iters = std::max<int64_t>(1, (g_opt.steps + envs - 1) / envs);
  auto t0 = clock::now();
  double c0 = cpu_seconds();
  for (int64_t t = 0; t < iters; ++t) vec.step(actions(t));
  const double step_s = std::chrono::duration<double>(clock::now() - t0).count();
  const double step_cpu = cpu_seconds() - c0;
  const auto episodes = vec.take_finished().size();

  const int64_t rounds = std::max<int64_t>(1, (g_opt.resets + envs - 1) / envs);
  t0 = clock::now();
  c0 = cpu_seconds();
  for (int64_t r = 0; r < rounds; ++r) vec.reset(g_opt.seed + 1000 + static_cast<uint64_t>(r * envs));
  const double reset_s = std::chrono::duration<double>(clock::now() - t0).count();
  const double reset_cpu = cpu_seconds() - c0;

  const int used = std::max(1, std::min(threads, envs));
  const double sps = static_cast<double>(iters * envs) / step_s;
  const double rps = static_cast<double>(rounds * envs) / reset_s;
  return {{"env", g_opt.env},
          {"obs", part},
          {"envs", envs},
          {"threads", threads},
          {"steps", iters * envs},
          {"seconds", step_s},
          {"steps_per_s", sps},
          {"steps_per_s_per_thread", sps / used},
          {"steps_per_cpu_s", static_cast<double>(iters * envs) / step_cpu},
          {"episodes_finished", episodes},
          {"resets", rounds * envs},
          {"resets_per_s", rps},
          {"reset_ms", 1000.0 * used / rps},
          {"reset_cpu_ms", 1000.0 * reset_cpu / static_cast<double>(rounds * envs)}};
}

int bench(const RunnerContext& context) {
  il::PluginRegistry reg = context.registry();
  il::EnvFactory factory(reg, tool::env_component(reg, g_opt.env, g_opt.params));
  const auto& space = factory.observation_space();
  std::vector<std::string> parts = g_opt.obs;
  if (parts.empty()) {
    for (const char* p : {"pixels", "state"})
      if (space.find(p)) parts.push_back(p);
    if (parts.empty()) parts.push_back(space.parts.at(0).name);
  }
  for (const auto& p : parts) space.at(p);  // unknown part: an error naming the known ones
  if (!g_opt.action_low.empty() || !g_opt.action_high.empty()) {
    const auto dim = static_cast<std::size_t>(factory.action_space().dim());
    if (g_opt.action_low.size() != dim || g_opt.action_high.size() != dim)
      throw il::Error("--action-low and --action-high need " + std::to_string(dim) + " values each");
  }
  std::vector<std::pair<int, int>> configs;  // (envs, threads)
  if (g_opt.envs <= 0 && g_opt.threads <= 0)
    configs = {{1, 1}, {2, 2}};
  else if (g_opt.threads <= 0)
    configs = {
        {g_opt.envs, std::min<int>(g_opt.envs, static_cast<int>(std::max(1u, std::thread::hardware_concurrency())))}};
  else if (g_opt.envs <= 0)
    configs = {{g_opt.threads, g_opt.threads}};
  else
    configs = {{g_opt.envs, g_opt.threads}};
  for (const auto& part : parts)
    for (auto [n, t] : configs) std::cout << bench_one(factory, part, n, t).dump() << std::endl;
  return 0;
}

}  // namespace

void setup_bench(CLI::App& cmd) {
  auto* c = &cmd;
  c->add_option("env", g_opt.env, "Environment plugin")->required();
  c->add_option("--obs", g_opt.obs, "Observation part(s) to produce (default: pixels and state, each alone)")
      ->delimiter(',');
  c->add_option("--envs", g_opt.envs, "Environment copies")->check(CLI::PositiveNumber);
  c->add_option("--threads", g_opt.threads, "Worker threads")->check(CLI::PositiveNumber);
  c->add_option("--steps", g_opt.steps, "Timed env steps per configuration (all copies)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  c->add_option("--resets", g_opt.resets, "Timed resets per configuration")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  c->add_option("--seed", g_opt.seed, "First reset seed")->capture_default_str();
  c->add_option("--action-low", g_opt.action_low, "Random actions: per-dimension lower bound (default: the space's)")
      ->delimiter(',');
  c->add_option("--action-high", g_opt.action_high, "Random actions: per-dimension upper bound")->delimiter(',');
  tool::add_param_option(c, g_opt.params);
}

int run_bench(const RunnerContext& context) { return bench(context); }
