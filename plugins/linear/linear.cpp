// linear: a = clip(W s + b) on a float observation part, with a flat parameter vector for
// black-box optimisers. Weights are saved as JSON (linear.json) in the checkpoint.
#include <algorithm>
#include <nlohmann/json.hpp>

#include "il/files.h"
#include "il/policy.h"

namespace {

// The options, each declared once (il::declare_fields): name, default, doc and range together.
struct LinearArgs {
  std::string observation = "state";
  template <class F>
  void fields(F& f) {
    f("observation", observation, "Observation part to read (float32)");
  }
};

class Linear final : public il::Policy {
 public:
  Linear(const il::Params& p, const il::CreateContext& ctx) : part_(il::read_fields<LinearArgs>(p).observation) {
    if (!ctx.observation_space || !ctx.action_space) throw il::Error("linear needs the environment's spaces");
    const auto& box = ctx.observation_space->at(part_).box;
    if (box.dtype != il::DType::Float32)
      throw il::Error("linear needs a float32 observation part, '" + part_ + "' is " + il::dtype_name(box.dtype));
    if (ctx.action_space->discrete) throw il::Error("linear needs a continuous action space");
    in_ = box.numel();
    out_ = ctx.action_space->box.numel();
    act_ = *ctx.action_space;
    w_.assign(static_cast<std::size_t>((in_ + 1) * out_), 0.0);
  }
  std::string observation_part() const override { return part_; }
  void act(const il::ObservationBatch& obs, std::span<float> actions, bool) override {
    const float* s = obs.part<float>(part_);
    for (int64_t i = 0; i < obs.size(); ++i, s += in_) {
      for (int64_t o = 0; o < out_; ++o) {
        const double* row = &w_[static_cast<std::size_t>(o * (in_ + 1))];
        double a = row[in_];
        for (int64_t k = 0; k < in_; ++k) a += row[k] * s[k];
        actions[i * out_ + o] = std::clamp(static_cast<float>(a), act_.box.low_at(o), act_.box.high_at(o));
      }
    }
  }
  std::vector<double> parameters() const override { return w_; }
  void set_parameters(const std::vector<double>& p) override {
    if (p.size() != w_.size())
      throw il::Error("linear: " + std::to_string(p.size()) + " parameters given, expected " +
                      std::to_string(w_.size()));
    w_ = p;
  }
  void save(const std::filesystem::path& dir) const override {
    il::write_file_atomic(dir / "linear.json",
                          nlohmann::json{{"in", in_}, {"out", out_}, {"weights", w_}}.dump() + "\n");
  }
  void load(const std::filesystem::path& dir) override {
    auto path = dir / "linear.json";
    nlohmann::json j;
    try {
      j = nlohmann::json::parse(il::read_file(path));
      if (j.at("in").get<int64_t>() != in_ || j.at("out").get<int64_t>() != out_)
        throw il::Error("shape " + j["in"].dump() + "x" + j["out"].dump() + " does not match this environment");
      set_parameters(j.at("weights").get<std::vector<double>>());
    } catch (const nlohmann::json::exception& e) {
      throw il::Error(path.string() + ": corrupt weights: " + e.what());
    }
  }

 private:
  std::string part_;
  int64_t in_ = 0, out_ = 0;
  il::ActionSpace act_;
  std::vector<double> w_;  // out rows of (in weights, bias)
};

void describe(il::Schema& s) { il::declare_fields<LinearArgs>(s); }
il::PluginObject* create(const il::Params& p, const il::CreateContext& c) { return new Linear(p, c); }

}  // namespace

IL_PLUGIN(il::PluginKind::Policy, "Linear policy a = clip(W s + b) with a flat parameter vector", nullptr, describe,
          create, nullptr)
