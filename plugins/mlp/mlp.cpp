// mlp: a small action regressor for float observation parts (point_mass or car_racing `state`),
// trained by `bc` / `dagger` like the `cnn` policy. MLP (hidden layers `layers`, `activation`),
// linear output y; the env action is y clipped to the action bounds and the regression target is
// the expert action itself (to_network = identity), so the loss is the env-space MSE inside the
// bounds.
#include <sstream>

#include "il/nn/torch_policy.h"

namespace {

struct NetImpl : torch::nn::Module {
  NetImpl(int64_t in, int64_t out, const std::vector<int64_t>& hidden, const std::string& activation) {
    body = register_module("body", il::nn::make_mlp(in, hidden, activation));
    head = register_module("head", torch::nn::Linear(hidden.empty() ? in : hidden.back(), out));
  }
  torch::nn::Sequential body{nullptr};
  torch::nn::Linear head{nullptr};
};
TORCH_MODULE(Net);

// The options, each declared once (il::declare_fields): name, default, doc and range together.
struct MlpArgs {
  std::string observation = "state";
  std::vector<int64_t> layers{64, 64};
  std::string activation = "relu";
  template <class F>
  void fields(F& f) {
    f("observation", observation, "Observation part to read (float32)");
    f("layers", layers, "Hidden layer sizes").min(1);
    f("activation", activation, "Hidden activation").choices({"relu", "tanh"});
  }
};

class Mlp final : public il::nn::ActionRegressor {
 public:
  Mlp(const il::Params& p, const il::CreateContext& ctx) : Mlp(il::read_fields<MlpArgs>(p), ctx) {}
  Mlp(const MlpArgs& a, const il::CreateContext& ctx) : ActionRegressor(ctx, a.observation), activation_(a.activation) {
    const auto& box = observation_box();
    if (box.dtype != il::DType::Float32)
      throw il::Error("mlp needs a float32 observation part, '" + observation_part() + "' is " +
                      il::dtype_name(box.dtype));
    hidden_ = a.layers;
    net_ = Net(box.numel(), action_space().box.numel(), hidden_, activation_);
  }
  torch::nn::Module& module() override { return *net_; }

  torch::Tensor forward(const torch::Tensor& obs) override {
    auto x = obs.reshape({obs.size(0), -1}).to(torch::kFloat32);
    return net_->head(net_->body->is_empty() ? x : net_->body->forward(x));
  }
  torch::Tensor to_env(const torch::Tensor& y) const override {
    return torch::max(torch::min(y, action_high()), action_low());
  }
  torch::Tensor to_network(const torch::Tensor& a) const override { return a; }
  std::string torchscript_forward() const override {
    std::ostringstream s;
    s << "def forward(self, obs: Tensor) -> Tensor:\n    x = obs.reshape([obs.size(0), -1]).float()\n";
    for (std::size_t i = 0; i < hidden_.size(); ++i)
      s << "    x = torch." << activation_ << "(torch.linear(x, self.body_" << 2 * i << "_weight, self.body_" << 2 * i
        << "_bias))\n";
    s << "    y = torch.linear(x, self.head_weight, self.head_bias)\n"
         "    return torch.max(torch.min(y, self.action_high), self.action_low)\n";
    return s.str();
  }

 private:
  std::string activation_;
  std::vector<int64_t> hidden_;
  Net net_{nullptr};
};

void describe(il::Schema& s) { il::declare_fields<MlpArgs>(s); }
il::PluginObject* create(const il::Params& p, const il::CreateContext& c) { return new Mlp(p, c); }

}  // namespace

IL_PLUGIN(il::PluginKind::Policy, "MLP action regressor for float observations (clipped linear actions), for bc/dagger",
          nullptr, describe, create, nullptr)
