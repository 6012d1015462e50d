// ppo_bench: PPO timesteps/s on car_racing for the tutorial's pixel configuration (SB3 CnnPolicy
// hyperparameters: 8 envs, n_steps 512, batch 256, 10 epochs) and for the state expert's
// configuration, then the BC network's training samples/s (batch 64/256, channels_last or not)
// and inference rate. Anchor: SB3 PPO CnnPolicy runs 57 timesteps/s on this machine type.
//   ppo_bench [--iterations N] [--threads T] [--skip-ppo] [--skip-bc]
#include <unistd.h>
#include <chrono>
#include <cstring>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "il/files.h"
#include "il/nn/torch_policy.h"
#include "il/progress.h"
#include "il/registry.h"
#include "il/run.h"
#include "il/spec.h"

namespace fs = std::filesystem;
using nlohmann::json;

static json run_ppo(il::PluginRegistry& reg, const std::string& name, const std::string& stage_yaml, int threads) {
  fs::path dir = fs::temp_directory_path() / ("ppo_bench_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  std::string spec = "experiment: ppo_bench\nseed: 0\nthreads: " + std::to_string(threads) +
                     "\nenv: {plugin: car_racing}\nstages: [train]\ntrain:\n" + stage_yaml;
  auto s = il::parse_spec(spec, name, {}, reg);
  il::RunOptions ro;
  ro.run_dir = dir;
  il::run_experiment(s, reg, ro);
  double rollout = 0, train = 0, steps = 0;
  std::istringstream lines(il::read_file(dir / "metrics.jsonl", il::kMaxMetricsBytes));
  for (std::string line; std::getline(lines, line);) {
    json j = json::parse(line);
    if (!j.contains("time/rollout_s")) continue;
    rollout += j["time/rollout_s"].get<double>(), train += j["time/train_s"].get<double>();
    steps = j["step"].get<double>();
  }
  json out = {{"config", name},
              {"timesteps", steps},
              {"timesteps_per_s", steps / (rollout + train)},
              {"rollout_steps_per_s", steps / rollout},
              {"rollout_fraction", rollout / (rollout + train)}};
  fs::remove_all(dir);
  return out;
}

static json bench_bc(il::PluginRegistry& reg, bool channels_last, int64_t batch, int iters) {
  il::ObservationSpace obs;
  obs.parts.push_back({"pixels", il::Box{{96, 96, 3}, il::DType::UInt8, {0}, {255}}});
  il::ActionSpace act;
  act.box = il::Box{{3}, il::DType::Float32, {-1, 0, 0}, {1, 1, 1}};
  auto spec =
      il::component_from_yaml(std::string("{plugin: cnn, channels_last: ") + (channels_last ? "true" : "false") + "}",
                              il::PluginKind::Policy, "bench", reg);
  il::CreateContext ctx{&obs, &act};
  auto policy = reg.create_as<il::Policy>(spec, ctx);
  auto* net = dynamic_cast<il::nn::ActionRegressor*>(policy.get());
  torch::optim::Adam opt(net->module().parameters(), torch::optim::AdamOptions(1e-3));
  torch::Tensor x = torch::randint(0, 256, {batch, 96, 96, 3}).to(torch::kUInt8);
  torch::Tensor target = torch::rand({batch, 3});
  auto step = [&] {
    opt.zero_grad();
    auto loss = torch::mse_loss(net->forward(x), net->to_network(target));
    loss.backward();
    opt.step();
  };
  for (int i = 0; i < 3; ++i) step();
  auto t0 = std::chrono::steady_clock::now();
  for (int i = 0; i < iters; ++i) step();
  double train_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  torch::InferenceMode im;
  torch::Tensor x1 = x.slice(0, 0, 1);
  for (int i = 0; i < 5; ++i) net->forward(x1);
  t0 = std::chrono::steady_clock::now();
  for (int i = 0; i < 50; ++i) net->forward(x1);
  double infer1 = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() / 50;
  t0 = std::chrono::steady_clock::now();
  for (int i = 0; i < 5; ++i) net->forward(x);
  double infer_b = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() / 5;
  return {{"channels_last", channels_last},
          {"batch", batch},
          {"train_samples_per_s", batch * iters / train_s},
          {"infer_batch1_ms", infer1 * 1e3},
          {"infer_samples_per_s", batch / infer_b}};
}

int main(int argc, char** argv) {
  int iterations = 2, threads = 2;
  bool ppo = true, bc = true;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--iterations") && i + 1 < argc)
      iterations = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--threads") && i + 1 < argc)
      threads = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--skip-ppo"))
      ppo = false;
    else if (!std::strcmp(argv[i], "--skip-bc"))
      bc = false;
    else {
      std::cerr << "usage: ppo_bench [--iterations N] [--threads T] [--skip-ppo] [--skip-bc]\n";
      return 2;
    }
  }
  try {
    il::Progress::set_quiet(true);
    il::PluginRegistry reg(il::PluginRegistry::default_search_path());
    json results = json::array();
    if (ppo) {
      const std::string t = std::to_string(threads);
      // The tutorial's SB3 CnnPolicy configuration (configs/expert_pixels.yaml).
      results.push_back(run_ppo(reg, "pixels_cnn_actor_critic",
                                "  plugin: ppo\n  policy: {plugin: cnn_actor_critic}\n  n_envs: 8\n  n_steps: 512\n"
                                "  batch_size: 256\n  n_epochs: 10\n  learning_rate: 0.0003\n  torch_threads: " +
                                    t + "\n  total_timesteps: " + std::to_string(4096 * iterations) + "\n",
                                threads));
      std::cout << results.back().dump() << std::endl;
      // The state expert's configuration (configs/expert_state.yaml).
      // Keep in step with configs/expert_state.yaml.
      std::string state =
          "  plugin: ppo\n  policy: {plugin: mlp_actor_critic, observation: state, pi_layers: [128, 128],\n"
          "    vf_layers: [128, 128], log_std_init: -1.0, normalize_observations: true}\n"
          "  n_envs: 16\n  n_steps: 256\n  batch_size: 512\n  n_epochs: 10\n  normalize_reward: true\n"
          "  torch_threads: 1\n"
          "  total_timesteps: " +
          std::to_string(4096 * iterations) + "\n";
      results.push_back(run_ppo(reg, "state_mlp_actor_critic", state, threads));
      std::cout << results.back().dump() << std::endl;
    }
    if (bc) {
      il::nn::configure_torch(threads);
      for (bool cl : {true, false})
        for (int64_t b : {64, 256}) {
          results.push_back(bench_bc(reg, cl, b, b == 64 ? 40 : 12));
          std::cout << results.back().dump() << std::endl;
        }
    }
  } catch (const std::exception& e) {
    std::cerr << "ppo_bench: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
