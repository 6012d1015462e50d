// mlp_actor_critic: SB3's MlpPolicy for a float observation part (e.g. car_racing `state`).
// Separate policy and value networks (SB3 default net_arch pi=[64, 64], vf=[64, 64], tanh), a
// linear action head giving the Gaussian mean, a state-independent log_std (init log_std_init =
// 0), SB3's orthogonal initialisation (gain sqrt(2) hidden, 0.01 action head, 1 value head).
// Optional observation normalisation (running mean/std, clip 10, like VecNormalize) lives in the
// model, so a checkpoint carries its statistics; PPO updates them.
#include <cmath>
#include <sstream>

#include "il/nn/torch_policy.h"

namespace {

using il::nn::ActorCriticOutput;

struct NetImpl : torch::nn::Module {
  NetImpl(int64_t in, int64_t out, const std::vector<int64_t>& pi_arch, const std::vector<int64_t>& vf_arch,
          const std::string& activation, double log_std_init, bool normalize) {
    pi = register_module("pi", il::nn::make_mlp(in, pi_arch, activation));
    vf = register_module("vf", il::nn::make_mlp(in, vf_arch, activation));
    action_net = register_module("action_net", torch::nn::Linear(pi_arch.empty() ? in : pi_arch.back(), out));
    value_net = register_module("value_net", torch::nn::Linear(vf_arch.empty() ? in : vf_arch.back(), 1));
    log_std = register_parameter("log_std", torch::full({out}, log_std_init));
    if (normalize) obs_rms = register_module("obs_rms", il::nn::RunningMeanStd(std::vector<int64_t>{in}));
    // SB3 ActorCriticPolicy(ortho_init=True): hidden layers sqrt(2), policy head 0.01, value head 1.
    for (auto& m : pi->children()) il::nn::orthogonal_init(*m, std::sqrt(2.0));
    for (auto& m : vf->children()) il::nn::orthogonal_init(*m, std::sqrt(2.0));
    il::nn::orthogonal_init(*action_net, 0.01);
    il::nn::orthogonal_init(*value_net, 1.0);
  }
  torch::nn::Sequential pi{nullptr}, vf{nullptr};
  torch::nn::Linear action_net{nullptr}, value_net{nullptr};
  torch::Tensor log_std;
  il::nn::RunningMeanStd obs_rms{nullptr};
};
TORCH_MODULE(Net);

// The options, each declared once (il::declare_fields): name, default, doc and range together.
struct MlpActorCriticArgs {
  std::string observation = "state";
  std::vector<int64_t> pi_layers{64, 64};
  std::vector<int64_t> vf_layers{64, 64};
  std::string activation = "tanh";
  double log_std_init = 0.0;
  bool normalize_observations = false;
  template <class F>
  void fields(F& f) {
    f("observation", observation, "Observation part to read (float32)");
    f("pi_layers", pi_layers, "Hidden layer sizes of the policy network (SB3 net_arch pi)").range(1, 100000);
    f("vf_layers", vf_layers, "Hidden layer sizes of the value network (SB3 net_arch vf)").range(1, 100000);
    f("activation", activation, "Hidden activation (SB3 MlpPolicy default: tanh)").choices({"tanh", "relu"});
    f("log_std_init", log_std_init, "Initial log standard deviation of the Gaussian").range(-20, 5);
    f("normalize_observations", normalize_observations,
      "Normalise observations with running mean/std (clip 10) kept in the model; PPO updates them");
  }
};

class MlpActorCritic final : public il::nn::ActorCritic {
 public:
  MlpActorCritic(const il::Params& p, const il::CreateContext& ctx)
      : MlpActorCritic(il::read_fields<MlpActorCriticArgs>(p), ctx) {}
  MlpActorCritic(const MlpActorCriticArgs& a, const il::CreateContext& ctx)
      : ActorCritic(ctx, a.observation), activation_(a.activation) {
    const auto& box = observation_box();
    if (box.dtype != il::DType::Float32)
      throw il::Error("mlp_actor_critic needs a float32 observation part, '" + observation_part() + "' is " +
                      il::dtype_name(box.dtype));
    pi_ = a.pi_layers;
    vf_ = a.vf_layers;
    net_ =
        Net(box.numel(), action_space().box.numel(), pi_, vf_, activation_, a.log_std_init, a.normalize_observations);
  }
  torch::nn::Module& module() override { return *net_; }
  il::nn::RunningMeanStdImpl* obs_normalizer() override { return net_->obs_rms ? net_->obs_rms.get() : nullptr; }

  ActorCriticOutput forward(const torch::Tensor& obs) override {
    auto x = obs.reshape({obs.size(0), -1});
    if (net_->obs_rms) x = net_->obs_rms->normalize(x);
    auto mean = net_->action_net(net_->pi->is_empty() ? x : net_->pi->forward(x));
    auto value = net_->value_net(net_->vf->is_empty() ? x : net_->vf->forward(x)).squeeze(-1);
    return {mean, net_->log_std, value};
  }

 protected:
  std::string torchscript_mean() const override {
    std::ostringstream s;
    s << "    x = obs.reshape([obs.size(0), -1]).float()\n";
    if (net_->obs_rms)
      s << "    x = torch.clamp((x - self.obs_rms_mean.float()) / torch.sqrt(self.obs_rms_var + 1e-8).float(), -10.0, "
           "10.0)\n";
    for (std::size_t i = 0; i < pi_.size(); ++i)
      s << "    x = torch." << activation_ << "(torch.linear(x, self.pi_" << 2 * i << "_weight, self.pi_" << 2 * i
        << "_bias))\n";
    s << "    mean = torch.linear(x, self.action_net_weight, self.action_net_bias)\n";
    return s.str();
  }

 private:
  std::string activation_;
  std::vector<int64_t> pi_, vf_;
  Net net_{nullptr};
};

void describe(il::Schema& s) { il::declare_fields<MlpActorCriticArgs>(s); }
il::PluginObject* create(const il::Params& p, const il::CreateContext& c) { return new MlpActorCritic(p, c); }

}  // namespace

IL_PLUGIN(il::PluginKind::Policy, "SB3 MlpPolicy equivalent: Gaussian actor-critic MLP on a float observation part",
          nullptr, describe, create, nullptr)
