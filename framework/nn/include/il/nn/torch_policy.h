// Torch policies. TorchPolicy implements il::Policy around a torch::nn::Module (saved as
// model.pt in the checkpoint directory) and hands the module to trainers. Two families:
//   ActorCritic     - Gaussian policy + value function, trained by PPO (SB3 ActorCriticPolicy).
//   ActionRegressor - a network that outputs actions directly, trained by behaviour cloning.
// Trainers reach them with dynamic_cast from the il::Policy a StageContext made.
#pragma once
#include <filesystem>
#include <tuple>

#include "il/nn/gaussian.h"
#include "il/nn/normalizer.h"
#include "il/nn/runtime.h"
#include "il/plugin.h"
#include "il/policy.h"

namespace il::nn {

class IL_NN_API TorchPolicy : public il::Policy {
 public:
  // part: the observation part read; the spaces come from the factory's CreateContext.
  TorchPolicy(const CreateContext& ctx, std::string part);
  ~TorchPolicy() override;

  std::string observation_part() const override { return part_; }
  // The network (parameters, buffers, train()/eval()). Trainers optimise module().parameters().
  virtual torch::nn::Module& module() = 0;
  const torch::nn::Module& module() const { return const_cast<TorchPolicy*>(this)->module(); }

  // The observation part as a tensor [N, *shape] aliasing the batch (no copy).
  torch::Tensor observation_tensor(const ObservationBatch& batch) const;
  const Box& observation_box() const { return obs_box_; }
  const ActionSpace& action_space() const { return act_; }
  const torch::Tensor& action_low() const { return low_; }
  const torch::Tensor& action_high() const { return high_; }

  void seed(uint64_t seed) override;
  at::Generator& generator() { return gen_; }
  // model.pt: torch::serialize archive of module(). load() re-applies the memory format.
  void save(const std::filesystem::path& dir) const override;
  void load(const std::filesystem::path& dir) override;

  // TorchScript source of `def forward(self, obs: Tensor) -> Tensor` returning the deterministic
  // env action for a batch of raw observations ([N, *shape], uint8 or float32). Parameters and
  // buffers are attributes named like named_parameters() with '.' -> '_'; action_low/action_high
  // are attributes too. Empty: export not supported. See export.h.
  virtual std::string torchscript_forward() const { return {}; }

 protected:
  // Called after load() (e.g. to convert conv weights to channels_last again: loading replaces
  // the parameters' storage).
  virtual void after_load() {}

 private:
  std::string part_;
  Box obs_box_;
  ActionSpace act_;
  torch::Tensor low_, high_;
  at::Generator gen_;
};

struct ActorCriticOutput {
  torch::Tensor mean;     // [N, act_dim], unbounded (SB3: actions are clipped only for the env)
  torch::Tensor log_std;  // [act_dim]
  torch::Tensor value;    // [N]
};

class IL_NN_API ActorCritic : public TorchPolicy {
 public:
  using TorchPolicy::TorchPolicy;
  ~ActorCritic() override;
  // obs: a raw observation tensor [N, *shape] as observation_tensor() gives (uint8 or float32).
  virtual ActorCriticOutput forward(const torch::Tensor& obs) = 0;
  // The observation normaliser inside the model, or null when the policy does not normalise.
  // PPO updates it from rollouts; it is saved with the model.
  virtual RunningMeanStdImpl* obs_normalizer() { return nullptr; }

  DiagGaussian distribution(const ActorCriticOutput& out) const { return {out.mean, out.log_std}; }
  // SB3 evaluate_actions: value [N], log_prob [N], entropy [N] of the given (unclipped) actions.
  std::tuple<torch::Tensor, torch::Tensor, torch::Tensor> evaluate_actions(const torch::Tensor& obs,
                                                                           const torch::Tensor& actions);
  // Mean (deterministic) or sample, clipped to the action bounds like SB3 does for a Box.
  void act(const ObservationBatch& obs, std::span<float> actions, bool deterministic) override;
  std::string torchscript_forward() const override;

 protected:
  // TorchScript for the mean action given obs, for torchscript_forward(): body lines computing a
  // tensor named `mean` from `obs`, indented by 4 spaces.
  virtual std::string torchscript_mean() const { return {}; }
};

class IL_NN_API ActionRegressor : public TorchPolicy {
 public:
  using TorchPolicy::TorchPolicy;
  ~ActionRegressor() override;
  // Network output y [N, act_dim] (for the `cnn` policy: tanh outputs in [-1, 1]).
  virtual torch::Tensor forward(const torch::Tensor& obs) = 0;
  // Network output -> env action, and env action -> the network-space target for a loss.
  virtual torch::Tensor to_env(const torch::Tensor& y) const = 0;
  virtual torch::Tensor to_network(const torch::Tensor& action) const = 0;
  // to_env(forward(obs)); deterministic either way.
  void act(const ObservationBatch& obs, std::span<float> actions, bool deterministic) override;
};

// Writes a [N, d] float tensor into an action span.
IL_NN_API void copy_actions(const torch::Tensor& a, std::span<float> actions);

}  // namespace il::nn
