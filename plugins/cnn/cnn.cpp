// cnn: the tutorial's behaviour-cloning network, exactly. Input 96x96x3 uint8 NHWC -> NCHW float
// / 255; Conv(3,32,8,s4)+ReLU, Conv(32,64,4,s2)+ReLU, Conv(64,64,3,s1)+ReLU, Flatten,
// Linear(4096,256)+ReLU, Linear(256,3)+Tanh: 1,125,539 parameters.
//
// Action mapping (tanh output y in [-1, 1]^d -> env bounds), parameter `action_mapping`:
//   clip   (default, what the tutorial does): a = clamp(y, low, high). For CarRacing steer is y,
//          gas/brake are max(y, 0). BC targets are the expert actions themselves; the frequent
//          "no brake" target 0 sits in tanh's linear middle instead of its saturated end, and
//          any negative output still means exactly 0.
//   affine: a = low + (y + 1) / 2 * (high - low) (gas = (y + 1) / 2); uses the whole tanh range
//          but a target of exactly 0 brake needs y = -1 (saturation), so it leaves a small brake.
// A BC trainer gets the network with dynamic_cast<il::nn::ActionRegressor*>, computes
// forward(observation_tensor(batch)) and regresses it onto to_network(expert actions).
#include "il/nn/nature_cnn.h"
#include "il/nn/packed_linear.h"
#include "il/nn/torch_policy.h"

namespace {

struct NetImpl : torch::nn::Module {
  NetImpl(int64_t c, int64_t h, int64_t w, int64_t out) {
    cnn = register_module("cnn", il::nn::nature_cnn_convs(c));
    fc = register_module("fc", torch::nn::Linear(il::nn::nature_cnn_features(h, w), 256));
    head = register_module("head", torch::nn::Linear(256, out));
  }
  torch::nn::Sequential cnn{nullptr};
  torch::nn::Linear fc{nullptr}, head{nullptr};
};
TORCH_MODULE(Net);

// The options, each declared once (il::declare_fields): name, default, doc and range together.
struct CnnArgs {
  std::string observation = "pixels";
  std::string action_mapping = "clip";
  bool channels_last = true;
  template <class F>
  void fields(F& f) {
    f("observation", observation, "Observation part to read (uint8 HxWxC image)");
    f("action_mapping", action_mapping, "tanh output -> env bounds: clip (tutorial) or affine")
        .choices({"clip", "affine"});
    f("channels_last", channels_last, "channels_last memory format (measured ~3x faster training with oneDNN)");
  }
};

class Cnn final : public il::nn::ActionRegressor {
 public:
  Cnn(const il::Params& p, const il::CreateContext& ctx) : Cnn(il::read_fields<CnnArgs>(p), ctx) {}
  Cnn(const CnnArgs& a, const il::CreateContext& ctx)
      : ActionRegressor(ctx, a.observation), channels_last_(a.channels_last), affine_(a.action_mapping == "affine") {
    const auto& box = observation_box();
    if (box.dtype != il::DType::UInt8 || box.shape.size() != 3)
      throw il::Error("cnn needs a uint8 HxWxC image part, '" + observation_part() + "' is " + box.str());
    net_ = Net(box.shape[2], box.shape[0], box.shape[1], action_space().box.numel());
    after_load();
  }
  torch::nn::Module& module() override { return *net_; }

  torch::Tensor forward(const torch::Tensor& obs) override {
    auto x = net_->cnn->forward(il::nn::images_to_float(obs, channels_last_));
    // Without autograd (rollouts, evaluation) the linear layers take the packed kernel: same bits.
    return torch::tanh(head_(*net_->head, torch::relu(fc_(*net_->fc, x))));
  }
  torch::Tensor to_env(const torch::Tensor& y) const override {
    if (affine_) return action_low() + (y + 1) * 0.5 * (action_high() - action_low());
    return torch::max(torch::min(y, action_high()), action_low());
  }
  torch::Tensor to_network(const torch::Tensor& a) const override {
    if (affine_) return (a - action_low()) / (action_high() - action_low()) * 2 - 1;
    return a;
  }
  std::string torchscript_forward() const override {
    std::string s = "def forward(self, obs: Tensor) -> Tensor:\n" + il::nn::nature_cnn_torchscript("cnn_") +
                    "    x = torch.relu(torch.linear(x, self.fc_weight, self.fc_bias))\n"
                    "    y = torch.tanh(torch.linear(x, self.head_weight, self.head_bias))\n";
    if (affine_) return s + "    return self.action_low + (y + 1.0) * 0.5 * (self.action_high - self.action_low)\n";
    return s + "    return torch.max(torch.min(y, self.action_high), self.action_low)\n";
  }

 protected:
  void after_load() override {
    if (channels_last_) il::nn::to_channels_last(*net_);
  }

 private:
  bool channels_last_, affine_;
  Net net_{nullptr};
  il::nn::PackedLinear fc_, head_;
};

void describe(il::Schema& s) { il::declare_fields<CnnArgs>(s); }
il::PluginObject* create(const il::Params& p, const il::CreateContext& c) { return new Cnn(p, c); }

}  // namespace

IL_PLUGIN(il::PluginKind::Policy, "The tutorial's BC CNN (1,125,539 parameters, tanh actions)", nullptr, describe,
          create, nullptr)
