// car_racing_pilot_eval: runs the pilot's control law (pilot.h) directly on CarRacingSim over a
// seed range and prints mean/std reward, lap rate and mean episode length; optionally tunes the
// parameters by coordinate search on the given (training) seeds.
//
//   car_racing_pilot_eval [--seeds A:B] [--set name=value]... [--threads N] [--per-episode]
//                         [--trace SEED] [--tune ROUNDS --tune-params a,b,c] [--probe] [--bench-act]
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "pilot.h"
#include "sim/car_racing_sim.h"

namespace {

using car_racing_pilot::PILOT_PARAMS;
using car_racing_pilot::PilotParams;

struct Episode {
  int64_t seed = 0;
  double reward = 0;
  int steps = 0;
  bool lap = false;
  int tiles = 0, n_tiles = 0;
};

Episode run_episode(int64_t seed, const PilotParams& p, bool trace = false) {
  car_racing::CarRacingSim sim;
  sim.reset(static_cast<uint64_t>(seed));
  std::array<float, car_racing::STATE_DIM> s{};
  Episode ep;
  ep.seed = seed;
  while (true) {
    sim.state(s);
    float a[3];
    car_racing_pilot::PilotDebug dbg;
    car_racing_pilot::pilot_act(s.data(), p, a, &dbg);
    const auto r = sim.step(a[0], a[1], a[2]);
    ep.reward += r.reward;
    ep.steps += 1;
    if (trace)
      std::printf(
          "%4d tile %3d/%3d v %6.2f vt %6.2f L %5.1f kmax %.4f d %6.2f he %6.3f yaw %6.3f vy %6.2f | %6.3f %5.2f %5.2f "
          "grass %d%d%d%d\n",
          ep.steps, sim.nearest_tile(), sim.num_tiles(), dbg.v, dbg.v_target, dbg.lookahead, dbg.kappa_max, s[8], s[9],
          s[2], s[1], a[0], a[1], a[2], (int)s[31], (int)s[32], (int)s[33], (int)s[34]);
    if (r.terminated || r.truncated) {
      ep.lap = r.lap_finished;
      break;
    }
  }
  ep.tiles = sim.tile_visited_count();
  ep.n_tiles = sim.num_tiles();
  return ep;
}

std::vector<Episode> run_seeds(const std::vector<int64_t>& seeds, const PilotParams& p, int threads) {
  std::vector<Episode> out(seeds.size());
  std::atomic<size_t> next{0};
  auto worker = [&] {
    for (size_t i; (i = next.fetch_add(1)) < seeds.size();) out[i] = run_episode(seeds[i], p);
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(worker);
  worker();
  for (auto& t : pool) t.join();
  return out;
}

struct Summary {
  double mean = 0, std = 0, lap_rate = 0, mean_steps = 0, min = 0, missed_tiles = 0;
};

Summary summarize(const std::vector<Episode>& eps) {
  Summary s;
  s.min = 1e9;
  for (const auto& e : eps) {
    s.mean += e.reward;
    s.lap_rate += e.lap;
    s.mean_steps += e.steps;
    s.min = std::min(s.min, e.reward);
    s.missed_tiles += e.n_tiles - e.tiles;
  }
  const double n = static_cast<double>(eps.size());
  s.mean /= n;
  s.lap_rate /= n;
  s.mean_steps /= n;
  s.missed_tiles /= n;
  for (const auto& e : eps) s.std += (e.reward - s.mean) * (e.reward - s.mean);
  s.std = std::sqrt(s.std / n);  // population std, like numpy.std
  return s;
}

// Tuning objective: the mean reward, with a penalty on the worst episode (robustness).
double objective(const Summary& s) { return s.mean + 0.25 * std::min(0.0, s.min - 900.0); }

double* param(PilotParams& p, const std::string& name) {
  for (const auto& info : PILOT_PARAMS)
    if (name == info.name) return &(p.*(info.member));
  std::fprintf(stderr, "unknown parameter %s\n", name.c_str());
  std::exit(2);
}

std::vector<int64_t> parse_seeds(const std::string& s) {
  std::vector<int64_t> out;
  const auto colon = s.find(':');
  if (colon == std::string::npos) {
    std::stringstream ss(s);
    std::string item;
    while (std::getline(ss, item, ',')) out.push_back(std::stoll(item));
  } else {
    const int64_t a = std::stoll(s.substr(0, colon)), b = std::stoll(s.substr(colon + 1));
    for (int64_t i = a; i < b; ++i) out.push_back(i);
  }
  return out;
}

void print_params(const PilotParams& p) {
  for (const auto& info : PILOT_PARAMS) std::printf("  %-16s %g\n", info.name, p.*(info.member));
}

// Car-model probe: mass, full-gas acceleration and braking decelerations on the start straight.
void probe() {
  car_racing::CarRacingSim sim;
  sim.reset(0);
  float m = sim.hull_b2()->GetMass();
  for (int k = 0; k < 4; ++k) m += sim.wheel_b2(k)->GetMass();
  std::printf("mass hull+wheels %.3f kg (hull %.3f)\n", m, sim.hull_b2()->GetMass());
  for (double brake : {0.05, 0.1, 0.2, 0.4, 0.6, 0.8, 0.9}) {
    for (double tc : {0.0, 1.0}) {
      car_racing::CarRacingSim s2;
      s2.reset(0);
      std::array<float, car_racing::STATE_DIM> s{};
      int t = 0;
      double v = 0;
      // accelerate on a straight line (steering by heading error only)
      for (; t < 40; ++t) {
        s2.state(s);
        float gas = 1.0f;
        if (tc > 0 && 0.5 * (s[5] + s[6]) * car_racing_pilot::WHEEL_RADIUS - s[0] > 6) gas = 0.0f;
        s2.step(static_cast<float>(0.0), gas, 0.0f);
        if (t % 10 == 9) std::printf("%s", ""), v = s[0];
      }
      s2.state(s);
      const double v0 = s[0];
      for (int k = 0; k < 10; ++k) s2.step(0.0f, 0.0f, static_cast<float>(brake));
      s2.state(s);
      std::printf("tc %.0f: v after 40 steps %.2f (%.1f m/s^2); brake %.2f: decel %.1f m/s^2 over 10 steps\n", tc, v0,
                  v0 / 0.8, brake, (v0 - s[0]) / 0.2);
      (void)v;
    }
  }
}

// Cost of the control law alone: states recorded along one driven lap, then pilot_act timed.
void bench_act(const PilotParams& p) {
  car_racing::CarRacingSim sim;
  sim.reset(0);
  std::vector<std::array<float, car_racing::STATE_DIM>> states;
  for (int t = 0; t < 1000; ++t) {
    std::array<float, car_racing::STATE_DIM> s{};
    sim.state(s);
    states.push_back(s);
    float a[3];
    car_racing_pilot::pilot_act(s.data(), p, a);
    const auto r = sim.step(a[0], a[1], a[2]);
    if (r.terminated || r.truncated) break;
  }
  double sink = 0;
  const int reps = 200;
  const auto t0 = std::chrono::steady_clock::now();
  for (int r = 0; r < reps; ++r)
    for (const auto& s : states) {
      float a[3];
      car_racing_pilot::pilot_act(s.data(), p, a);
      sink += a[0] + a[1] + a[2];
    }
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("{\"pilot_act_us\": %.3f, \"calls\": %zu, \"checksum\": %.3f}\n", 1e6 * secs / (reps * states.size()),
              reps * states.size(), sink);
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<int64_t> seeds = parse_seeds("0:20");
  PilotParams p;
  int threads = 1, tune_rounds = 0;
  int64_t trace_seed = -1;
  bool per_episode = false;
  std::vector<std::string> tune_params;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "%s needs a value\n", a.c_str());
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--seeds") {
      seeds = parse_seeds(next());
    } else if (a == "--set") {
      const std::string kv = next();
      const auto eq = kv.find('=');
      if (eq == std::string::npos) return std::fprintf(stderr, "--set expects name=value\n"), 2;
      *param(p, kv.substr(0, eq)) = std::stod(kv.substr(eq + 1));
    } else if (a == "--threads") {
      threads = std::max(1, std::stoi(next()));
    } else if (a == "--trace") {
      trace_seed = std::stoll(next());
    } else if (a == "--bench-act") {
      bench_act(p);
      return 0;
    } else if (a == "--probe") {
      probe();
      return 0;
    } else if (a == "--per-episode") {
      per_episode = true;
    } else if (a == "--tune") {
      tune_rounds = std::stoi(next());
    } else if (a == "--tune-params") {
      std::stringstream ss(next());
      std::string item;
      while (std::getline(ss, item, ',')) tune_params.push_back(item);
    } else {
      std::fprintf(stderr, "unknown argument %s\n", a.c_str());
      return 2;
    }
  }
  if (trace_seed >= 0) {
    const Episode e = run_episode(trace_seed, p, true);
    std::printf("seed %lld reward %.2f steps %d lap %d tiles %d/%d\n", (long long)e.seed, e.reward, e.steps, e.lap,
                e.tiles, e.n_tiles);
    return 0;
  }
  if (tune_rounds > 0) {
    if (tune_params.empty())
      for (const auto& info : PILOT_PARAMS) tune_params.push_back(info.name);
    Summary best = summarize(run_seeds(seeds, p, threads));
    double best_obj = objective(best);
    std::printf("start: mean %.2f std %.2f min %.1f laps %.2f steps %.1f\n", best.mean, best.std, best.min,
                best.lap_rate, best.mean_steps);
    double scale = 0.2;
    for (int round = 0; round < tune_rounds; ++round) {
      bool improved = false;
      for (const auto& name : tune_params) {
        for (double dir : {+1.0, -1.0}) {
          PilotParams q = p;
          double* v = param(q, name);
          const double old = *v;
          *v = old == 0 ? dir * scale : old * (1 + dir * scale);
          const Summary s = summarize(run_seeds(seeds, q, threads));
          const double obj = objective(s);
          if (obj > best_obj + 1e-9) {
            std::printf("round %d %-16s %g -> %g: mean %.2f std %.2f min %.1f laps %.2f steps %.1f\n", round,
                        name.c_str(), old, *v, s.mean, s.std, s.min, s.lap_rate, s.mean_steps);
            std::fflush(stdout);
            p = q;
            best = s;
            best_obj = obj;
            improved = true;
            break;
          }
        }
      }
      if (!improved) {
        scale *= 0.5;
        std::printf("round %d: no improvement, step %.3f\n", round, scale);
        if (scale < 0.01) break;
      }
    }
    std::printf("tuned parameters:\n");
    print_params(p);
  }
  const auto t0 = std::chrono::steady_clock::now();
  const auto eps = run_seeds(seeds, p, threads);
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const Summary s = summarize(eps);
  if (per_episode)
    for (const auto& e : eps)
      std::printf("seed %lld reward %.2f steps %d lap %d tiles %d/%d\n", (long long)e.seed, e.reward, e.steps, e.lap,
                  e.tiles, e.n_tiles);
  std::printf(
      "{\"episodes\": %zu, \"mean_reward\": %.3f, \"std_reward\": %.3f, \"min_reward\": %.3f, \"lap_rate\": %.3f, "
      "\"mean_steps\": %.1f, \"missed_tiles\": %.2f, \"seconds_per_episode\": %.4f, \"threads\": %d}\n",
      eps.size(), s.mean, s.std, s.min, s.lap_rate, s.mean_steps, s.missed_tiles, secs * threads / eps.size(), threads);
  return 0;
}
