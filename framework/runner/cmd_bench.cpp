// runner bench ENV [--obs PART] [--envs N] [--threads T] [--steps K] [--actions drive|uniform|FILE]:
// throughput of an environment through the VecEnv the learners use, one JSON object per
// configuration on stdout:
//   steps_per_s             env steps per second, all copies together (autoresets included)
//   steps_per_s_per_thread  steps_per_s / min(threads, envs)
//   resets_per_s, reset_ms  seeded resets per second, and per-thread time of one reset
//   steps_per_cpu_s         steps per second of process CPU time: the per-core figure that stays
//                           meaningful when other processes share the cores
//   step_time_us            one thread's time per env step: {"total": us} and, when the env measures
//                           them (Env::phase_seconds), its phases (car_racing: physics, render)
//                           and "other", the rest
//   actions, action_source  the workload: drive (the env's typical_action_box(), else its action
//                           space), uniform (the action space) or a file of actions, replayed
// Without --obs, --envs, --threads it sweeps {pixels, state} x {1 env 1 thread, 2 envs 2 threads}
// (the parts the env has). Random actions come from a fixed seed.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>
#include <thread>

#include "commands.h"
#include "il/env.h"
#include "il/files.h"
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
  std::string actions = "drive";  // drive | uniform | FILE
  std::vector<float> action_low, action_high;
} g_opt;

// The actions the timed loop replays: a box to draw from, or a list read from a file.
struct Workload {
  std::string source;                      // what the JSON reports as action_source
  std::vector<float> low, high;            // continuous draws (empty: the action space's box)
  std::vector<std::vector<float>> listed;  // --actions FILE
};

double cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

// A file of actions: one action per line (numbers separated by spaces or commas; '#' starts a
// comment), or a JSON array of actions (arrays, or numbers for one-element actions).
std::vector<std::vector<float>> read_action_file(const fs::path& file, const il::ActionSpace& space) {
  const std::string text = il::read_file(file);
  const std::string where = "--actions " + file.string();
  std::vector<std::vector<float>> actions;
  const auto first = text.find_first_not_of(" \t\r\n");
  if (first != std::string::npos && text[first] == '[') {
    json j = json::parse(text, nullptr, false);
    if (!j.is_array()) throw il::Error(where + ": not valid JSON (expected an array of actions)");
    for (const auto& e : j) {
      std::vector<float> a;
      if (e.is_number())
        a.push_back(e.get<float>());
      else if (e.is_array() && std::all_of(e.begin(), e.end(), [](const json& x) { return x.is_number(); }))
        for (const auto& x : e) a.push_back(x.get<float>());
      else
        throw il::Error(where + ": action " + std::to_string(actions.size()) + " is not a number or a list of numbers");
      actions.push_back(std::move(a));
    }
  } else {
    std::istringstream in(text);
    std::string line;
    for (int n = 1; std::getline(in, line); ++n) {
      line = line.substr(0, line.find('#'));
      std::replace(line.begin(), line.end(), ',', ' ');
      std::istringstream ls(line);
      std::vector<float> a;
      std::string w;
      while (ls >> w) {
        char* end = nullptr;
        const float v = std::strtof(w.c_str(), &end);
        if (end != w.c_str() + w.size())
          throw il::Error(where + ":" + std::to_string(n) + ": '" + w + "' is not a number");
        a.push_back(v);
      }
      if (!a.empty()) actions.push_back(std::move(a));
    }
  }
  if (actions.empty()) throw il::Error(where + ": holds no action");
  for (std::size_t i = 0; i < actions.size(); ++i) {
    try {
      il::check_action(space, actions[i], "the env");
    } catch (const std::exception& e) {
      throw il::Error(where + ": action " + std::to_string(i) + ": " + e.what());
    }
  }
  return actions;
}

// --actions and --action-low/--action-high -> the workload; the env tells what "drive" means.
Workload make_workload(const il::EnvFactory& factory) {
  const il::ActionSpace& space = factory.action_space();
  const auto dim = static_cast<std::size_t>(space.dim());
  Workload w;
  const bool named = g_opt.actions == "drive" || g_opt.actions == "uniform";
  const bool box_given = !g_opt.action_low.empty() || !g_opt.action_high.empty();
  if (!named) {
    if (box_given) throw il::Error("--action-low/--action-high draw random actions; --actions FILE replays a file");
    if (!il::entry_exists(g_opt.actions))
      throw il::Error("--actions " + g_opt.actions + ": expected drive, uniform or a file of actions (no such file)");
    w.listed = read_action_file(g_opt.actions, space);
    w.source = "file " + g_opt.actions + " (" + std::to_string(w.listed.size()) + " actions)";
    return w;
  }
  if (box_given) {
    if (space.discrete) throw il::Error("--action-low/--action-high: the env's actions are discrete");
    if (g_opt.action_low.size() != dim || g_opt.action_high.size() != dim)
      throw il::Error("--action-low and --action-high need " + std::to_string(dim) + " values each");
    w.low = g_opt.action_low, w.high = g_opt.action_high;
    w.source = "--action-low/--action-high";
    return w;
  }
  w.source = "the action space";
  if (g_opt.actions == "drive" && !space.discrete) {
    if (auto box = factory.make()->typical_action_box()) {
      const auto n = static_cast<std::size_t>(box->numel());
      if (n != dim || box->low.empty() || box->high.empty())
        throw il::Error(g_opt.env + ": typical_action_box() has " + std::to_string(n) + " elements, the action space " +
                        std::to_string(dim));
      for (std::size_t d = 0; d < dim; ++d) {
        w.low.push_back(box->low_at(static_cast<int64_t>(d)));
        w.high.push_back(box->high_at(static_cast<int64_t>(d)));
      }
      w.source = "the env's typical_action_box()";
    } else {
      w.source = "the action space (the env declares no typical_action_box())";
    }
  }
  return w;
}

// A fixed bank of actions per copy, replayed cyclically: no random draws in the timed loop. A file
// is played whole: its length rounded up to whole steps of every copy, if longer than the bank.
std::vector<float> action_bank(const il::ActionSpace& space, const Workload& w, int envs, int len) {
  const auto dim = static_cast<std::size_t>(space.dim());
  len = std::max<int>(len, static_cast<int>((w.listed.size() + envs - 1) / envs));
  std::vector<float> bank(static_cast<std::size_t>(len) * envs * dim);
  if (!w.listed.empty()) {  // copy e at step t plays action (t * envs + e) of the file
    for (std::size_t k = 0; k < bank.size() / dim; ++k)
      std::copy_n(w.listed[k % w.listed.size()].begin(), dim, bank.begin() + static_cast<std::ptrdiff_t>(k * dim));
    return bank;
  }
  std::mt19937_64 rng(12345);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  for (std::size_t i = 0; i < bank.size(); ++i) {
    const auto d = static_cast<int64_t>(i % dim);
    if (space.discrete) {
      bank[i] = static_cast<float>(
          std::min<int64_t>(space.n - 1, static_cast<int64_t>(u(rng) * static_cast<float>(space.n))));
    } else {
      const float l = w.low.empty() ? space.box.low_at(d) : w.low[d],
                  h = w.high.empty() ? space.box.high_at(d) : w.high[d];
      bank[i] = l + (h - l) * u(rng);
    }
  }
  return bank;
}

// The env copies' phase_seconds(), summed by phase name.
std::map<std::string, double> phase_totals(il::VecEnv& vec) {
  std::map<std::string, double> t;
  for (int i = 0; i < vec.size(); ++i)
    for (const auto& [name, s] : vec.env(i).phase_seconds()) t[name] += s;
  return t;
}

json bench_one(il::EnvFactory& factory, const Workload& workload, const std::string& part, int envs, int threads) {
  using clock = std::chrono::steady_clock;
  il::VecEnv vec(factory, envs, threads, {part});
  const auto dim = static_cast<std::size_t>(vec.action_space().dim());
  std::vector<float> bank = action_bank(vec.action_space(), workload, envs, 1024);
  const std::size_t stride = static_cast<std::size_t>(envs) * dim;
  const auto bank_len = static_cast<int64_t>(bank.size() / stride);
  auto actions = [&](int64_t t) { return std::span<const float>(bank.data() + (t % bank_len) * stride, stride); };

  vec.reset(g_opt.seed);
  for (int t = 0; t < 20; ++t) vec.step(actions(t));  // warm caches and buffers
  vec.take_finished();
  const int64_t iters = std::max<int64_t>(1, (g_opt.steps + envs - 1) / envs);
  const auto phases0 = phase_totals(vec);
  auto t0 = clock::now();
  double c0 = cpu_seconds();
  for (int64_t t = 0; t < iters; ++t) vec.step(actions(t));
  const double step_s = std::chrono::duration<double>(clock::now() - t0).count();
  const double step_cpu = cpu_seconds() - c0;
  const auto phases1 = phase_totals(vec);
  const auto episodes = vec.take_finished().size();

  const int64_t rounds = std::max<int64_t>(1, (g_opt.resets + envs - 1) / envs);
  t0 = clock::now();
  c0 = cpu_seconds();
  for (int64_t r = 0; r < rounds; ++r) vec.reset(g_opt.seed + 1000 + static_cast<uint64_t>(r * envs));
  const double reset_s = std::chrono::duration<double>(clock::now() - t0).count();
  const double reset_cpu = cpu_seconds() - c0;

  const int used = std::max(1, std::min(threads, envs));
  const double sps = static_cast<double>(iters * envs) / step_s;
  // One thread's time per env step, split into the phases the env measures (summed over copies)
  // and the rest (the vector env, observation copies, what the env does not measure).
  const double total_us = 1e6 * step_s * used / static_cast<double>(iters * envs);
  json split = {{"total", total_us}};
  double measured = 0;
  for (const auto& [name, s1] : phases1) {
    const auto before = phases0.find(name);
    const double s0 = before == phases0.end() ? 0.0 : before->second;
    const double us = 1e6 * (s1 - s0) / static_cast<double>(iters * envs);
    split[name] = us;
    measured += us;
  }
  if (!phases1.empty()) split["other"] = std::max(0.0, total_us - measured);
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
          {"step_time_us", split},
          {"actions", g_opt.actions},
          {"action_source", workload.source},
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
  const Workload workload = make_workload(factory);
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
    for (auto [n, t] : configs) std::cout << bench_one(factory, workload, part, n, t).dump() << std::endl;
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
  c->add_option("--actions", g_opt.actions,
                "drive (the env's typical actions, else uniform), uniform (over the action space) or FILE (one "
                "action per line, or a JSON array; replayed)")
      ->capture_default_str();
  c->add_option("--action-low", g_opt.action_low, "Random actions: per-dimension lower bound (default: the space's)")
      ->delimiter(',');
  c->add_option("--action-high", g_opt.action_high, "Random actions: per-dimension upper bound")->delimiter(',');
  tool::add_param_option(c, g_opt.params);
}

int run_bench(const RunnerContext& context) { return bench(context); }
