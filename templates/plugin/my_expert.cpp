// my_expert: a scripted policy for my_env. It checks the spaces it is made for, so a policy in
// the wrong env is a spec error at `runner validate`, not a wrong-sized write.
#include <algorithm>

#include "il/policy.h"

namespace {

// Options are declared once: name, default (the initialiser), doc and range together; describe()
// declares them from this list and the constructor reads them back through it.
struct Args {
  double gain = 0.8;
  template <class F>
  void fields(F& f) {
    f("gain", gain, "Action per unit of distance").range(0, 10);
  }
};

class MyExpert final : public il::Policy {
 public:
  MyExpert(const il::Params& p, const il::CreateContext& ctx) : gain_(il::read_fields<Args>(p).gain) {
    if (!ctx.observation_space || ctx.observation_space->at("position").box.numel() != 1 ||
        ctx.action_space->dim() != 1)
      throw il::Error("my_expert needs my_env's 1-value 'position' and a 1-D action");
  }
  std::string observation_part() const override { return "position"; }
  void act(const il::ObservationBatch& obs, std::span<float> actions, bool) override {
    const float* x = obs.part<float>("position");  // [N, 1]
    for (int64_t i = 0; i < obs.size(); ++i)       // exactly N * action_dim values, inside the bounds
      actions[static_cast<std::size_t>(i)] = std::clamp(static_cast<float>(-gain_ * x[i]), -1.0f, 1.0f);
  }

 private:
  double gain_;
};

void describe(il::Schema& s) { il::declare_fields<Args>(s); }
il::PluginObject* create(const il::Params& p, const il::CreateContext& c) { return new MyExpert(p, c); }

}  // namespace

IL_PLUGIN(il::PluginKind::Policy, "Scripted expert for my_env (template)", nullptr, describe, create, nullptr)
