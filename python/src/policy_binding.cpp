// Policies for Python: a policy plugin (scripted, or any plugin with its parameters) or a policy
// checkpoint (il::load_policy), acting on numpy batches of its observation part.
#include <cstring>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>

#include "common.h"
#include "il/checkpoint.h"
#include "il/env.h"
#include "il/policy.h"
#include "il/rollout.h"

namespace il_python {

namespace {

class PolicyCore {
 public:
  PolicyCore(std::shared_ptr<il::Policy> policy, il::ObservationSpace obs, il::ActionSpace act)
      : policy_(std::move(policy)), obs_(std::move(obs)), act_(std::move(act)), part_(policy_->observation_part()) {
    const auto* p = obs_.find(part_);
    if (!p)
      throw std::runtime_error("policy '" + policy_->component().plugin + "' reads the observation part '" + part_ +
                               "', which the space " + obs_.str() + " lacks");
    sub_.parts.push_back(*p);
  }

  // obs: [N, *shape] (or one observation [*shape]), or a dict holding the policy's part.
  py::array act(py::object obs, bool deterministic) {
    if (py::isinstance<py::dict>(obs)) {
      py::dict d = obs;
      if (!d.contains(part_))
        throw py::value_error("policy reads the observation part '" + part_ + "', not in the dict given");
      obs = d[py::str(part_)];
    }
    const il::Box& box = sub_.parts[0].box;
    py::array arr = box.dtype == il::DType::UInt8
                        ? py::array(py::array_t<uint8_t, py::array::c_style | py::array::forcecast>::ensure(obs))
                        : py::array(py::array_t<float, py::array::c_style | py::array::forcecast>::ensure(obs));
    if (!arr) throw py::value_error("policy.act: observations must be a numeric array");
    const auto rank = static_cast<py::ssize_t>(box.shape.size());
    const bool single = arr.ndim() == rank;
    bool ok = arr.ndim() == rank || arr.ndim() == rank + 1;
    for (py::ssize_t k = 0; ok && k < rank; ++k) ok = arr.shape(arr.ndim() - rank + k) == box.shape[k];
    if (!ok) {
      std::string got = "(";
      for (py::ssize_t k = 0; k < arr.ndim(); ++k) got += (k ? ", " : "") + std::to_string(arr.shape(k));
      throw py::value_error("policy.act: observations have shape " + got + (arr.ndim() == 1 ? ",)" : ")") +
                            ", expected (N, *shape) or shape for part '" + part_ + "' " + box.str());
    }
    const int64_t n = single ? 1 : arr.shape(0);
    if (batch_.size() != n) batch_ = il::ObservationBatch(sub_, n);
    std::memcpy(batch_.part_data(0), arr.data(), box.bytes() * static_cast<std::size_t>(n));
    const int64_t dim = act_.dim();
    std::span<const float> actions;
    {
      py::gil_scoped_release nogil;
      actions = guard_.act(*policy_, batch_, static_cast<std::size_t>(dim), deterministic);  // sizes checked
    }
    if (act_.discrete) {
      py::array_t<int64_t> out(single ? std::vector<py::ssize_t>{} : std::vector<py::ssize_t>{n});
      for (int64_t i = 0; i < n; ++i)
        out.mutable_data()[i] = static_cast<int64_t>(actions[static_cast<std::size_t>(i)]);
      return out;
    }
    py::array_t<float> out(single ? std::vector<py::ssize_t>{dim} : std::vector<py::ssize_t>{n, dim});
    std::memcpy(out.mutable_data(), actions.data(), actions.size() * sizeof(float));
    return out;
  }

  const il::Policy& policy() const { return *policy_; }
  il::Policy& policy() { return *policy_; }
  const il::ObservationSpace& observation_space() const { return obs_; }
  const il::ActionSpace& action_space() const { return act_; }

 private:
  std::shared_ptr<il::Policy> policy_;
  il::ObservationSpace obs_, sub_;
  il::ActionSpace act_;
  std::string part_;
  il::ObservationBatch batch_;
  il::GuardedActions guard_;
};

void spaces_from(const std::string& spaces_json, il::ObservationSpace& obs, il::ActionSpace& act) {
  try {
    il::spaces_from_json(spaces_json, obs, act);
  } catch (const std::exception& e) {
    throw py::value_error(std::string("invalid spaces: ") + e.what());
  }
}

}  // namespace

void bind_policy(py::module_& m) {
  py::class_<PolicyCore>(m, "PolicyCore")
      .def("act", &PolicyCore::act, py::arg("obs"), py::arg("deterministic") = true)
      .def("seed", [](PolicyCore& p, uint64_t s) { p.policy().seed(s); })
      .def_property_readonly("observation_part", [](const PolicyCore& p) { return p.policy().observation_part(); })
      .def_property_readonly("component",
                             [](const PolicyCore& p) { return il::component_to_yaml(p.policy().component()); })
      .def_property_readonly("observation_space",
                             [](const PolicyCore& p) { return observation_space_list(p.observation_space()); })
      .def_property_readonly("action_space", [](const PolicyCore& p) { return action_space_dict(p.action_space()); })
      .def("save", [](const PolicyCore& p, const std::string& dir) {
        il::save_policy(p.policy(), dir, p.observation_space(), p.action_space());
      });

  // A policy plugin acting in the spaces of an env (given as spaces JSON, see il::spaces_to_json).
  m.def(
      "make_policy",
      [](const std::string& plugin, const std::string& json, const std::string& spaces_json) {
        il::ObservationSpace obs;
        il::ActionSpace act;
        spaces_from(spaces_json, obs, act);
        auto spec = component_from_json(plugin, json, il::PluginKind::Policy, "il.load_policy('" + plugin + "')");
        il::CreateContext ctx{&obs, &act};
        auto policy = registry().create_as<il::Policy>(spec, ctx);
        return new PolicyCore(policy, obs, act);
      },
      py::arg("plugin"), py::arg("params_json"), py::arg("spaces_json"));

  m.def(
      "load_checkpoint",
      [](const std::string& dir) {
        auto policy = il::load_policy(dir, registry());
        std::ifstream f(std::filesystem::path(dir) / "policy.json");
        std::stringstream ss;
        ss << f.rdbuf();
        auto meta = nlohmann::json::parse(ss.str());
        il::ObservationSpace obs;
        il::ActionSpace act;
        il::spaces_from_json(meta.at("spaces").dump(), obs, act);
        return new PolicyCore(policy, obs, act);
      },
      py::arg("dir"));
  m.def("is_policy_checkpoint", [](const std::string& dir) { return il::is_policy_checkpoint(dir); });

  // Spaces JSON of an env plugin (for policies acting in it) without keeping the env.
  m.def(
      "env_spaces_json",
      [](const std::string& plugin, const std::string& json) {
        auto spec = component_from_json(plugin, json, il::PluginKind::Env, "il.load_policy(env='" + plugin + "')");
        auto env = registry().create_as<il::Env>(spec);
        return il::spaces_to_json(env->observation_space(), env->action_space());
      },
      py::arg("plugin"), py::arg("params_json"));
}

}  // namespace il_python
