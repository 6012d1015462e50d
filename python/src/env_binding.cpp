// Environments for Python: EnvCore (one env, observations returned as fresh arrays) and VecCore
// (il::VecEnv, stepped with the GIL released; observations, rewards and flags are numpy views of
// buffers allocated once, overwritten by the next step). python/il/env.py and vector.py wrap them
// in Gymnasium's API.
#include <algorithm>
#include <cstring>
#include <memory>
#include <optional>

#include "common.h"
#include "il/checkpoint.h"
#include "il/env.h"
#include "il/stage.h"
#include "il/vec_env.h"

namespace il_python {

namespace {

// The parts an observation mode returns: one name, or all parts (as_dict).
std::vector<int> part_indices(const il::ObservationSpace& space, const std::vector<std::string>& parts) {
  std::vector<int> idx;
  for (const auto& name : parts) {
    const auto* p = space.find(name);
    if (!p) {
      std::string known;
      for (const auto& n : space.names()) known += (known.empty() ? "'" : ", '") + n + "'";
      throw py::value_error("unknown observation part '" + name + "'; this env has " + known);
    }
    idx.push_back(static_cast<int>(p - space.parts.data()));
  }
  return idx;
}

py::dict info_dict(const il::Info& info) {
  py::dict d;
  for (const auto& [k, v] : info.items()) d[py::str(k)] = v;
  return d;
}

class EnvCore {
 public:
  // parts: the observation parts to produce and return; as_dict: return {name: array} instead of
  // the single part's array.
  EnvCore(std::shared_ptr<il::Env> env, std::vector<std::string> parts, bool as_dict)
      : env_(std::move(env)), name_(env_->component().plugin) {
    batch_ = il::ObservationBatch(env_->observation_space(), 1);
    obs_ = batch_.at(0);
    set_parts(std::move(parts), as_dict);
  }

  // Which parts the env produces and reset/step return (before the first reset).
  void set_parts(std::vector<std::string> parts, bool as_dict) {
    alive();
    if (parts.empty()) parts = env_->observation_space().names();
    auto idx = part_indices(env_->observation_space(), parts);
    if (!as_dict && idx.size() != 1) throw py::value_error("a non-dict observation has exactly one part");
    parts_ = std::move(idx);
    as_dict_ = as_dict;
    env_->request_parts(parts);
  }

  py::tuple reset(std::optional<uint64_t> seed) {
    alive();
    {
      py::gil_scoped_release nogil;
      info_.clear();
      env_->reset(seed, obs_, info_);
    }
    has_episode_ = true;
    return py::make_tuple(observation(), info_dict(info_));
  }

  py::tuple step(py::handle action) {
    alive();
    if (!has_episode_) throw std::runtime_error(name_ + ": step() called before reset(); call reset() first");
    convert_action(action, env_->action_space(), action_, name_);
    il::StepResult r;
    {
      py::gil_scoped_release nogil;
      info_.clear();
      r = env_->step(action_, obs_, info_);
    }
    return py::make_tuple(observation(), r.reward, r.terminated, r.truncated, info_dict(info_));
  }

  py::object render() {
    alive();
    int w = 0, h = 0;
    bool ok;
    {
      py::gil_scoped_release nogil;
      ok = env_->render(rgb_, w, h);
    }
    if (!ok) return py::none();
    py::array_t<uint8_t> out({h, w, 3});
    std::memcpy(out.mutable_data(), rgb_.data(), rgb_.size());
    return out;
  }

  void close() { env_.reset(), closed_ = true; }
  bool closed() const { return closed_; }
  const il::Env& env() const {
    if (!env_) throw std::runtime_error(name_ + ": the env is closed");
    return *env_;
  }
  std::string trace_json(const std::string& what) const { return env().trace_json(what.c_str()); }

 private:
  void alive() const {
    if (closed_) throw std::runtime_error(name_ + ": the env is closed (close() was called)");
  }
  py::object observation() const {
    const auto& space = env_->observation_space();
    if (!as_dict_) return copy_part(space.parts[parts_[0]].box, obs_.bytes(parts_[0]));
    py::dict d;
    for (int i : parts_) d[py::str(space.parts[i].name)] = copy_part(space.parts[i].box, obs_.bytes(i));
    return d;
  }

  std::shared_ptr<il::Env> env_;
  std::string name_;
  bool as_dict_ = true;
  std::vector<int> parts_;
  il::ObservationBatch batch_;
  il::Observation obs_;
  il::Info info_;
  std::vector<float> action_;
  std::vector<uint8_t> rgb_;
  bool has_episode_ = false, closed_ = false;
};

class VecCore {
 public:
  VecCore(const il::ComponentSpec& spec, int n, int threads, std::vector<std::string> parts)
      : factory_(registry(), spec), name_(spec.plugin), n_(n) {
    if (n < 1) throw py::value_error("num_envs must be at least 1, got " + std::to_string(n));
    if (threads < 1) threads = std::min(n, il::hardware_threads());
    const auto& space = factory_.observation_space();
    if (parts.empty()) parts = space.names();
    parts_ = part_indices(space, parts);
    part_names_ = parts;
    {
      py::gil_scoped_release nogil;
      vec_ = std::make_unique<il::VecEnv>(factory_, n, threads, parts);
    }
    for (int i : parts_) obs_.push_back(std::make_shared<Buffer>(space.parts[i].box.bytes() * n));
    rewards_ = std::make_shared<std::vector<double>>(n, 0.0);
    terminated_ = std::make_shared<Buffer>(n, 0);
    truncated_ = std::make_shared<Buffer>(n, 0);
    was_reset_ = std::make_shared<Buffer>(n, 0);
    threads_ = threads;
  }

  int size() const { return n_; }
  int threads() const { return threads_; }
  const il::VecEnv& vec() const {
    if (!vec_) throw std::runtime_error(name_ + ": the vector env is closed");
    return *vec_;
  }

  void reset(const std::vector<std::optional<uint64_t>>& seeds) {
    alive();
    if (static_cast<int>(seeds.size()) != vec_->size())
      throw py::value_error(name_ + ": reset() got " + std::to_string(seeds.size()) + " seeds for " +
                            std::to_string(vec_->size()) + " copies");
    {
      py::gil_scoped_release nogil;
      vec_->reset(seeds);
    }
    sync();
    has_episode_ = true;
  }

  void step(py::handle actions) {
    alive();
    if (!has_episode_) throw std::runtime_error(name_ + ": step() called before reset(); call reset() first");
    convert_actions(actions, vec_->action_space(), vec_->size(), actions_, name_);
    {
      py::gil_scoped_release nogil;
      vec_->step(actions_);
    }
    sync();
  }

  // A view of the [N, ...] buffer of part `name`. The buffers belong to this object (copied from
  // the VecEnv's after each step, so close() can free the envs while views are alive); a capsule
  // holding them is the arrays' base.
  py::array part_view(const std::string& name) {
    alive();
    for (std::size_t k = 0; k < part_names_.size(); ++k) {
      if (part_names_[k] != name) continue;
      const auto& box = vec_->observation_space().parts[parts_[k]].box;
      std::vector<py::ssize_t> shape{vec_->size()};
      shape.insert(shape.end(), box.shape.begin(), box.shape.end());
      return py::array(to_dtype(box.dtype), shape, obs_[k]->data(), owner(obs_[k]));
    }
    throw py::value_error("observation part '" + name + "' is not produced by this vector env");
  }
  py::array rewards_view() {
    return py::array_t<double>({size()}, {sizeof(double)}, rewards_->data(), owner(rewards_));
  }
  py::array flags_view(const std::string& which) {
    auto& v = which == "terminated" ? terminated_ : which == "truncated" ? truncated_ : was_reset_;
    return py::array(py::dtype("bool"), {size()}, {1}, v->data(), owner(v));
  }

  // Gymnasium's vector info: {key: float64[N], "_key": bool[N]} over the keys any copy set.
  py::dict infos() const {
    alive();
    const int n = vec_->size();
    std::vector<std::string> keys;
    for (int i = 0; i < n; ++i)
      for (const auto& kv : vec_->info(i).items())
        if (std::find(keys.begin(), keys.end(), kv.first) == keys.end()) keys.push_back(kv.first);
    py::dict d;
    for (const auto& k : keys) {
      py::array_t<double> values(n);
      py::array_t<bool> mask(n);
      double* pv = values.mutable_data();
      bool* pm = mask.mutable_data();
      for (int i = 0; i < n; ++i) {
        auto v = vec_->info(i).get(k);
        pv[i] = v.value_or(0.0);
        pm[i] = v.has_value();
      }
      d[py::str(k)] = values;
      d[py::str("_" + k)] = mask;
    }
    return d;
  }

  py::list take_finished() {
    alive();
    py::list out;
    for (const auto& e : vec_->take_finished()) {
      py::dict d;
      d["env"] = e.env;
      d["reward"] = e.reward;
      d["length"] = e.length;
      d["terminated"] = e.terminated;
      py::dict fi;
      for (const auto& [k, v] : e.final_info) fi[py::str(k)] = v;
      d["final_info"] = fi;
      out.append(d);
    }
    return out;
  }

  py::object render(int i) {
    alive();
    if (i < 0 || i >= vec_->size()) throw py::index_error("copy " + std::to_string(i) + " out of range");
    int w = 0, h = 0;
    bool ok;
    {
      py::gil_scoped_release nogil;
      ok = vec_->env(i).render(rgb_, w, h);
    }
    if (!ok) return py::none();
    py::array_t<uint8_t> out({h, w, 3});
    std::memcpy(out.mutable_data(), rgb_.data(), rgb_.size());
    return out;
  }

  void close() {
    py::gil_scoped_release nogil;
    vec_.reset();
  }
  bool closed() const { return !vec_; }

 private:
  void alive() const {
    if (!vec_) throw std::runtime_error(name_ + ": the vector env is closed (close() was called)");
  }
  // Copies the step's results into the buffers the views show (under the GIL: no Python code
  // reads them meanwhile).
  void sync() {
    const auto& obs = vec_->observations();
    for (std::size_t k = 0; k < parts_.size(); ++k)
      std::memcpy(obs_[k]->data(), obs.part_data(parts_[k]), obs_[k]->size());
    for (int i = 0; i < vec_->size(); ++i) {
      (*rewards_)[i] = vec_->rewards()[i];
      (*terminated_)[i] = vec_->terminated(i);
      (*truncated_)[i] = vec_->truncated(i);
      (*was_reset_)[i] = vec_->was_reset(i);
    }
  }
  template <class T>
  static py::capsule owner(const std::shared_ptr<T>& buffer) {
    return py::capsule(new std::shared_ptr<T>(buffer), [](void* p) { delete static_cast<std::shared_ptr<T>*>(p); });
  }
  using Buffer = std::vector<uint8_t>;

  il::EnvFactory factory_;
  std::string name_;
  std::unique_ptr<il::VecEnv> vec_;
  std::vector<int> parts_;
  std::vector<std::string> part_names_;
  std::vector<std::shared_ptr<Buffer>> obs_;
  std::shared_ptr<std::vector<double>> rewards_;
  std::shared_ptr<Buffer> terminated_, truncated_, was_reset_;
  std::vector<float> actions_;
  std::vector<uint8_t> rgb_;
  int n_ = 0, threads_ = 1;
  bool has_episode_ = false;
};

std::shared_ptr<il::Env> make_env_object(const std::string& plugin, const std::string& json) {
  auto spec = component_from_json(plugin, json, il::PluginKind::Env, "il.make('" + plugin + "')");
  return registry().create_as<il::Env>(spec);
}

}  // namespace

void bind_env(py::module_& m) {
  py::class_<EnvCore>(m, "EnvCore")
      .def(py::init([](const std::string& plugin, const std::string& json, std::vector<std::string> parts,
                       bool as_dict) { return new EnvCore(make_env_object(plugin, json), std::move(parts), as_dict); }),
           py::arg("plugin"), py::arg("params_json"), py::arg("parts"), py::arg("as_dict"))
      .def("set_parts", &EnvCore::set_parts, py::arg("parts"), py::arg("as_dict"))
      .def("reset", &EnvCore::reset, py::arg("seed") = py::none())
      .def("step", &EnvCore::step, py::arg("action"))
      .def("render", &EnvCore::render)
      .def("close", &EnvCore::close)
      .def_property_readonly("closed", &EnvCore::closed)
      .def_property_readonly("observation_space",
                             [](const EnvCore& e) { return observation_space_list(e.env().observation_space()); })
      .def_property_readonly("action_space", [](const EnvCore& e) { return action_space_dict(e.env().action_space()); })
      .def_property_readonly("component", [](const EnvCore& e) { return il::component_to_yaml(e.env().component()); })
      .def_property_readonly(
          "spaces_json",
          [](const EnvCore& e) { return il::spaces_to_json(e.env().observation_space(), e.env().action_space()); })
      .def("trace_json", &EnvCore::trace_json, py::arg("what"));

  py::class_<VecCore>(m, "VecCore")
      .def(py::init([](const std::string& plugin, const std::string& json, int n, int threads,
                       std::vector<std::string> parts) {
             auto spec = component_from_json(plugin, json, il::PluginKind::Env, "il.make_vec('" + plugin + "')");
             return new VecCore(spec, n, threads, std::move(parts));
           }),
           py::arg("plugin"), py::arg("params_json"), py::arg("num_envs"), py::arg("num_threads"), py::arg("parts"))
      .def("reset", &VecCore::reset, py::arg("seeds"))
      .def("step", &VecCore::step, py::arg("actions"))
      .def("part_view", &VecCore::part_view, py::arg("name"))
      .def("rewards_view", &VecCore::rewards_view)
      .def("flags_view", &VecCore::flags_view, py::arg("which"))
      .def("infos", &VecCore::infos)
      .def("take_finished", &VecCore::take_finished)
      .def("render", &VecCore::render, py::arg("index") = 0)
      .def("close", &VecCore::close)
      .def_property_readonly("closed", &VecCore::closed)
      .def_property_readonly("num_envs", &VecCore::size)
      .def_property_readonly("num_threads", &VecCore::threads)
      .def_property_readonly("observation_space",
                             [](const VecCore& v) { return observation_space_list(v.vec().observation_space()); })
      .def_property_readonly("action_space", [](const VecCore& v) { return action_space_dict(v.vec().action_space()); })
      .def_property_readonly("spaces_json", [](const VecCore& v) {
        return il::spaces_to_json(v.vec().observation_space(), v.vec().action_space());
      });
}

}  // namespace il_python
