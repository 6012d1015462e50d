// cnn_actor_critic: SB3's CnnPolicy. NatureCNN features (convs + Linear(n, 512) + ReLU) shared by
// the actor and the critic (share_features_extractor=True, net_arch [] as SB3 picks for NatureCNN),
// a linear Gaussian-mean head, a linear value head, state-independent log_std init 0, SB3's
// orthogonal init (sqrt(2) extractor, 0.01 action head, 1 value head). Images / 255 as SB3's
// normalize_images.
#include <cmath>

#include "il/nn/nature_cnn.h"
#include "il/nn/packed_linear.h"
#include "il/nn/torch_policy.h"

namespace {

struct NetImpl : torch::nn::Module {
  NetImpl(int64_t c, int64_t h, int64_t w, int64_t out, int64_t features, double log_std_init) {
    cnn = register_module("cnn", il::nn::nature_cnn_convs(c));
    linear = register_module("linear", torch::nn::Linear(il::nn::nature_cnn_features(h, w), features));
    action_net = register_module("action_net", torch::nn::Linear(features, out));
    value_net = register_module("value_net", torch::nn::Linear(features, 1));
    log_std = register_parameter("log_std", torch::full({out}, log_std_init));
    for (auto& m : cnn->children()) il::nn::orthogonal_init(*m, std::sqrt(2.0));
    il::nn::orthogonal_init(*linear, std::sqrt(2.0));
    il::nn::orthogonal_init(*action_net, 0.01);
    il::nn::orthogonal_init(*value_net, 1.0);
  }
  torch::nn::Sequential cnn{nullptr};
  torch::nn::Linear linear{nullptr}, action_net{nullptr}, value_net{nullptr};
  torch::Tensor log_std;
};
TORCH_MODULE(Net);

// The options, each declared once (il::declare_fields): name, default, doc and range together.
struct CnnActorCriticArgs {
  std::string observation = "pixels";
  int64_t features_dim = 512;
  double log_std_init = 0.0;
  bool channels_last = true;
  template <class F>
  void fields(F& f) {
    f("observation", observation, "Observation part to read (uint8 HxWxC image)");
    f("features_dim", features_dim, "NatureCNN output features").range(1, 100000);
    f("log_std_init", log_std_init, "Initial log standard deviation of the Gaussian").range(-20, 5);
    f("channels_last", channels_last, "channels_last memory format (measured faster with oneDNN)");
  }
};

class CnnActorCritic final : public il::nn::ActorCritic {
 public:
  CnnActorCritic(const il::Params& p, const il::CreateContext& ctx)
      : CnnActorCritic(il::read_fields<CnnActorCriticArgs>(p), ctx) {}
  CnnActorCritic(const CnnActorCriticArgs& a, const il::CreateContext& ctx)
      : ActorCritic(ctx, a.observation), channels_last_(a.channels_last) {
    const auto& box = observation_box();
    if (box.dtype != il::DType::UInt8 || box.shape.size() != 3)
      throw il::Error("cnn_actor_critic needs a uint8 HxWxC image part, '" + observation_part() + "' is " + box.str());
    net_ = Net(box.shape[2], box.shape[0], box.shape[1], action_space().box.numel(), a.features_dim, a.log_std_init);
    after_load();
  }
  torch::nn::Module& module() override { return *net_; }

  il::nn::ActorCriticOutput forward(const torch::Tensor& obs) override {
    // Without autograd (rollouts, evaluation) the features' linear layer takes the packed kernel: same bits.
    auto f = torch::relu(linear_(*net_->linear, net_->cnn->forward(il::nn::images_to_float(obs, channels_last_))));
    return {net_->action_net(f), net_->log_std, net_->value_net(f).squeeze(-1)};
  }

 protected:
  std::string torchscript_mean() const override {
    return il::nn::nature_cnn_torchscript("cnn_") +
           "    x = torch.relu(torch.linear(x, self.linear_weight, self.linear_bias))\n"
           "    mean = torch.linear(x, self.action_net_weight, self.action_net_bias)\n";
  }
  void after_load() override {
    if (channels_last_) il::nn::to_channels_last(*net_);
  }

 private:
  bool channels_last_;
  Net net_{nullptr};
  il::nn::PackedLinear linear_;
};

void describe(il::Schema& s) { il::declare_fields<CnnActorCriticArgs>(s); }
il::PluginObject* create(const il::Params& p, const il::CreateContext& c) { return new CnnActorCritic(p, c); }

}  // namespace

IL_PLUGIN(il::PluginKind::Policy, "SB3 CnnPolicy equivalent: NatureCNN actor-critic on images", nullptr, describe,
          create, nullptr)
