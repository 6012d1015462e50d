// peak_bench [--threads N] [--json FILE] [RUN_DIR]: what this machine's CPU can do for training,
// measured through libtorch in this run, and how close a finished run came to it.
//
//   peak      sgemm: torch::mm on square float32 matrices (512, 1024, 2048) with N intra-op threads,
//             the best GFLOP/s of several timed repeats; that is the ceiling of a training loop
//             made of convolutions and linear layers (oneDNN lowers both to GEMM-like kernels).
//             Measured twice, with OpenBLAS's own kernels for this CPU and with the Haswell
//             kernels the runner pins (docs/reliability.md, "Across machines"), each in its own
//             process (OpenBLAS reads OPENBLAS_CORETYPE when it is loaded): on an AVX-512 CPU the
//             pinned kernels reach about half of what the CPU does, while oneDNN's convolutions
//             still use AVX-512. The peak is the larger of the two.
//   RUN_DIR   for each stage whose summary has training_samples and time_split.training (BC,
//             DAgger): the FLOPs of one training sample of the stage's saved learner (its conv and
//             linear layers, fed in the order they were registered; training = forward + backward,
//             3x the forward minus the first layer's input gradient), the peak-limited rate
//             (peak / FLOPs), the rate the stage reached and its share of the peak. Then where the
//             run's wall time went: each stage's time_split categories (training, validation,
//             rollouts, evaluation, diagnostics, loading, benchmark), the rest of a stage's wall
//             time as "other", totals with shares of the run.
// The machine differs by up to ~40 % between hosts of one kind: the share of peak is the figure
// to compare, with the absolute numbers beside it.
#include <sys/wait.h>
#include <torch/torch.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <thread>

#include "il/checkpoint.h"
#include "il/files.h"
#include "il/nn/runtime.h"
#include "il/nn/torch_policy.h"
#include "il/registry.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// Best GFLOP/s of C = A B for n x n float32 over repeats of at least ~0.3 s each.
double sgemm_gflops(int64_t n) {
  torch::NoGradGuard ng;
  auto gen = at::make_generator<at::CPUGeneratorImpl>(1);
  auto a = torch::rand({n, n}, gen), b = torch::rand({n, n}, gen), c = torch::empty({n, n});
  torch::mm_out(c, a, b);  // warm-up: thread pool, page faults
  const double flop = 2.0 * static_cast<double>(n) * static_cast<double>(n) * static_cast<double>(n);
  double best = 0;
  for (int rep = 0; rep < 5; ++rep) {
    int64_t k = 0;
    auto t0 = Clock::now();
    double s = 0;
    do {
      torch::mm_out(c, a, b);
      ++k;
      s = seconds_since(t0);
    } while (s < 0.3);
    best = std::max(best, flop * static_cast<double>(k) / s / 1e9);
  }
  return best;
}

// The sgemm table of one process: GFLOP/s per size and the best.
json sgemm_table(int threads, bool print) {
  json gemm = json::object();
  double peak = 0;
  for (int64_t n : {512, 1024, 2048}) {
    const double g = sgemm_gflops(n);
    gemm[std::to_string(n)] = g;
    peak = std::max(peak, g);
    if (print) std::printf("  %5lld x %-5lld %7.1f GFLOP/s\n", static_cast<long long>(n), static_cast<long long>(n), g);
  }
  return {{"threads", threads}, {"sgemm_gflops", gemm}, {"peak_gflops", peak}};
}

// The other kernels' table from a child peak_bench (`--sgemm-only`): OPENBLAS_CORETYPE unset if
// it is set here, else set to the runner's Haswell. Called before torch starts its threads, so
// the fork is plain. Empty when the child cannot run or answers no JSON.
std::optional<json> other_kernels_table(int threads, const char* coretype) {
  char self[4096];
  const ssize_t len = ::readlink("/proc/self/exe", self, sizeof self - 1);
  if (len <= 0) return std::nullopt;
  self[len] = 0;
  std::vector<std::string> env;
  for (char** e = environ; *e; ++e)
    if (std::strncmp(*e, "OPENBLAS_CORETYPE=", 18) != 0) env.emplace_back(*e);
  if (!coretype) env.emplace_back("OPENBLAS_CORETYPE=Haswell");
  std::vector<char*> envp;
  for (auto& e : env) envp.push_back(e.data());
  envp.push_back(nullptr);
  std::string t = std::to_string(threads), mode = "--sgemm-only", flag = "--threads";
  char* args[] = {self, mode.data(), flag.data(), t.data(), nullptr};
  int fd[2];
  if (::pipe(fd) != 0) return std::nullopt;
  const pid_t pid = ::fork();
  if (pid < 0) {
    ::close(fd[0]);
    ::close(fd[1]);
    return std::nullopt;
  }
  if (pid == 0) {
    ::dup2(fd[1], 1);
    ::close(fd[0]);
    ::close(fd[1]);
    ::execve(self, args, envp.data());
    ::_exit(127);
  }
  ::close(fd[1]);
  std::string out;
  char buf[4096];
  for (ssize_t k; (k = ::read(fd[0], buf, sizeof buf)) != 0;) {
    if (k > 0)
      out.append(buf, static_cast<std::size_t>(k));
    else if (errno != EINTR)
      break;
  }
  ::close(fd[0]);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {}
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) return std::nullopt;
  try {  // the last line is the table (anything a library printed before it is skipped)
    while (!out.empty() && out.back() == '\n') out.pop_back();
    return json::parse(out.substr(out.rfind('\n') == std::string::npos ? 0 : out.rfind('\n') + 1));
  } catch (const json::exception&) {
    return std::nullopt;
  }
}

struct Layer {
  std::string what;
  double flops = 0;  // forward, one sample
};

// The forward FLOPs of one sample: conv and linear layers in registration order, starting from
// the policy's observation box (HxWxC images: C input channels at HxW).
std::vector<Layer> forward_flops(il::nn::TorchPolicy& policy, std::string& note) {
  const auto& shape = policy.observation_box().shape;
  int64_t h = 1, w = 1;
  if (shape.size() == 3) h = shape[0], w = shape[1];
  std::vector<Layer> layers;
  for (const auto& m : policy.module().modules(/*include_self=*/false)) {
    if (auto* c = m->as<torch::nn::Conv2d>()) {
      const auto& o = c->options;
      const auto* pad = c10::get_if<torch::ExpandingArray<2>>(&o.padding());
      if (!pad) {
        note = "a convolution with 'same'/'valid' padding: not counted";
        continue;
      }
      const int64_t kh = (*o.kernel_size())[0], kw = (*o.kernel_size())[1];
      const int64_t oh = (h + 2 * (**pad)[0] - (*o.dilation())[0] * (kh - 1) - 1) / (*o.stride())[0] + 1;
      const int64_t ow = (w + 2 * (**pad)[1] - (*o.dilation())[1] * (kw - 1) - 1) / (*o.stride())[1] + 1;
      const double f = 2.0 * static_cast<double>(o.in_channels() / o.groups() * o.out_channels() * kh * kw * oh * ow);
      layers.push_back({"conv " + std::to_string(o.in_channels()) + "->" + std::to_string(o.out_channels()) + " " +
                            std::to_string(kh) + "x" + std::to_string(kw) + " -> " + std::to_string(oh) + "x" +
                            std::to_string(ow),
                        f});
      h = oh, w = ow;
    } else if (auto* l = m->as<torch::nn::Linear>()) {
      const auto& o = l->options;
      layers.push_back({"linear " + std::to_string(o.in_features()) + "->" + std::to_string(o.out_features()),
                        2.0 * static_cast<double>(o.in_features() * o.out_features())});
    }
  }
  return layers;
}

std::string fmt(const char* f, double v) {
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

int run(int argc, char** argv) {
  int threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  std::string json_out;
  fs::path run_dir;
  bool sgemm_only = false;  // the child's mode: the sgemm table as JSON on stdout, nothing else
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    if (a == "--sgemm-only") {
      sgemm_only = true;
    } else if (a == "--threads" && i + 1 < argc) {
      threads = std::stoi(argv[++i]);
      if (threads < 1 || threads > 1024) throw il::Error("--threads: expected 1..1024");
    } else if (a == "--json" && i + 1 < argc) {
      json_out = argv[++i];
    } else if (a == "-h" || a == "--help") {
      std::cout << "usage: peak_bench [--threads N] [--json FILE] [RUN_DIR]\n";
      return 0;
    } else if (!a.empty() && a[0] != '-' && run_dir.empty()) {
      run_dir = a;
    } else {
      throw il::Error("unknown argument '" + a + "' (usage: peak_bench [--threads N] [--json FILE] [RUN_DIR])");
    }
  }
  const char* coretype = std::getenv("OPENBLAS_CORETYPE");
  std::optional<json> other;
  if (!sgemm_only) other = other_kernels_table(threads, coretype);
  il::nn::configure_torch(threads);
  if (sgemm_only) {
    std::cout << sgemm_table(threads, false).dump() << std::endl;
    return 0;
  }
  const std::string here = coretype ? std::string("OPENBLAS_CORETYPE=") + coretype : "OpenBLAS's own kernels";
  std::printf("sgemm peak through libtorch, %d thread(s), %s:\n", threads, here.c_str());
  const json mine = sgemm_table(threads, true);
  double peak = mine["peak_gflops"].get<double>();
  std::printf("  peak %.1f GFLOP/s\n", peak);
  json out = {{"threads", threads}, {"sgemm_gflops", mine["sgemm_gflops"]}};
  json kernels = json::array({{{"kernels", here}, {"peak_gflops", peak}}});
  if (other && (*other)["peak_gflops"].is_number()) {
    const double p = (*other)["peak_gflops"].get<double>();
    const std::string there = coretype ? "OpenBLAS's own kernels" : "OPENBLAS_CORETYPE=Haswell (the runner's)";
    std::printf("  with %s: peak %.1f GFLOP/s\n", there.c_str(), p);
    kernels.push_back({{"kernels", there}, {"peak_gflops", p}});
    peak = std::max(peak, p);
  } else {
    std::printf("  (the other kernels could not be measured: a child peak_bench did not run)\n");
  }
  std::printf("  the machine's peak: %.1f GFLOP/s\n", peak);
  out["kernels"] = kernels;
  out["peak_gflops"] = peak;
  if (run_dir.empty()) {
    if (!json_out.empty()) il::write_file_atomic(json_out, out.dump(2) + "\n");
    return 0;
  }

  const fs::path summary_file = run_dir / "summary.json", state_file = run_dir / "state.json";
  json summary, state;
  try {
    summary = json::parse(il::read_file(summary_file));
    state = json::parse(il::read_file(state_file));
  } catch (const json::exception& e) {
    throw il::Error(run_dir.string() + ": summary.json / state.json: not JSON (" + e.what() + ")");
  }
  if (!summary["stages"].is_object()) throw il::Error(summary_file.string() + ": no 'stages' object");
  il::PluginRegistry registry(il::PluginRegistry::default_search_path());

  // Training stages against the peak.
  json training = json::array();
  std::printf("\ntraining against the peak (%s):\n", run_dir.c_str());
  for (const auto& [stage, s] : summary["stages"].items()) {
    if (!s.is_object() || !s["training_samples"].is_number() || !s["time_split"].is_object() ||
        !s["time_split"]["training"].is_number())
      continue;
    const double samples = s["training_samples"].get<double>(), train_s = s["time_split"]["training"].get<double>();
    const json& outputs = state["stages"][stage]["outputs"];
    if (!outputs.is_object() || !outputs["policy"].is_string()) continue;
    const fs::path policy_dir = run_dir / outputs["policy"].get<std::string>();
    auto policy = il::load_policy(policy_dir, registry);
    auto* tp = dynamic_cast<il::nn::TorchPolicy*>(policy.get());
    if (!tp) continue;
    std::string note;
    auto layers = forward_flops(*tp, note);
    double fwd = 0;
    for (const auto& l : layers) fwd += l.flops;
    // Backward: the weight gradient and the input gradient each cost about one forward; the first
    // layer needs no input gradient.
    const double per_sample = layers.empty() ? 0 : 3 * fwd - layers.front().flops;
    if (per_sample <= 0) continue;
    const double limit = peak * 1e9 / per_sample, rate = train_s > 0 ? samples / train_s : 0;
    std::printf("  %s: %s, %.1f MFLOP per training sample\n", stage.c_str(), policy->component().plugin.c_str(),
                per_sample / 1e6);
    for (const auto& l : layers) std::printf("      %-34s %8.2f MFLOP forward\n", l.what.c_str(), l.flops / 1e6);
    if (!note.empty()) std::printf("      note: %s\n", note.c_str());
    std::printf("    %.0f samples in %.1f s: %.0f samples/s = %.1f %% of the peak-limited %.0f samples/s\n", samples,
                train_s, rate, 100 * rate / limit, limit);
    training.push_back({{"stage", stage},
                        {"policy", policy->component().plugin},
                        {"mflop_per_sample", per_sample / 1e6},
                        {"samples", samples},
                        {"training_s", train_s},
                        {"samples_per_s", rate},
                        {"peak_limited_samples_per_s", limit},
                        {"share_of_peak", rate / limit}});
  }
  if (training.empty()) std::printf("  no stage reported training_samples and time_split.training\n");
  out["training"] = training;

  // Where the run's time went.
  std::map<std::string, double> total;
  double wall = 0;
  json stages = json::object();
  std::printf("\nwall time by stage and category:\n");
  for (const auto& [stage, s] : summary["stages"].items()) {
    if (!s.is_object() || !s["wall_time_s"].is_number()) continue;
    const double w = s["wall_time_s"].get<double>();
    wall += w;
    double accounted = 0;
    std::string line;
    json split = json::object();
    if (s["time_split"].is_object())
      for (const auto& [k, v] : s["time_split"].items())
        if (v.is_number() && v.get<double>() > 0) {
          accounted += v.get<double>();
          total[k] += v.get<double>();
          split[k] = v;
          line += " " + k + " " + fmt("%.1f", v.get<double>());
        }
    const double other = std::max(0.0, w - accounted);
    total["other"] += other;
    split["other"] = other;
    stages[stage] = split;
    std::printf("  %-14s %8.1f s:%s other %.1f\n", stage.c_str(), w, line.c_str(), other);
  }
  std::printf("  %-14s %8.1f s (%.2f min)\n", "run", wall, wall / 60);
  json shares = json::object();
  for (const auto& [k, v] : total) {
    std::printf("    %-12s %8.1f s  %5.1f %%\n", k.c_str(), v, wall > 0 ? 100 * v / wall : 0.0);
    shares[k] = {{"seconds", v}, {"share", wall > 0 ? v / wall : 0.0}};
  }
  out["run"] = {{"dir", run_dir.string()}, {"wall_s", wall}, {"stages", stages}, {"categories", shares}};
  if (!json_out.empty()) il::write_file_atomic(json_out, out.dump(2) + "\n");
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const std::exception& e) {
    std::cerr << "peak_bench: " << e.what() << "\n";
    return 1;
  }
}
