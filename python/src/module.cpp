// il._il: the compiled core of the Python package `il` (python/il/*.py is the Gymnasium-facing
// layer). Plugins are found with the framework's PluginRegistry in the folders il/__init__.py
// computes (IL_PLUGIN_PATH, then the install folder relative to this module, then the build tree).
#include <cmath>
#include <memory>

#include "common.h"
#include "il/env.h"
#include "il/stats.h"
#include "il/threadpool.h"

namespace il_python {

namespace {
// Never destroyed: plugin libraries stay mapped until the interpreter exits, whatever order
// Python tears modules down in.
il::PluginRegistry* g_registry = nullptr;
}  // namespace

il::PluginRegistry& registry() {
  if (!g_registry) throw std::runtime_error("il: the plugin path is not set (il/__init__.py sets it on import)");
  return *g_registry;
}

void set_plugin_path(const std::vector<std::string>& dirs) {
  std::vector<il::fs::path> path(dirs.begin(), dirs.end());
  g_registry = new il::PluginRegistry(std::move(path));
}

void throw_value_error(const il::SpecErrors& e, const std::string& label) {
  std::string msg;
  for (const auto& err : e.errors()) {
    msg += msg.empty() ? "" : "\n";
    msg += label + ": " + (err.key().empty() ? "" : err.key() + ": ") + err.message();
  }
  if (msg.empty()) msg = label + ": " + e.what();
  throw py::value_error(msg);
}

il::ComponentSpec component_from_json(const std::string& plugin, const std::string& json, il::PluginKind kind,
                                      const std::string& label) {
  // The plugin must exist (RuntimeError with the registry's "did you mean") before its parameters
  // are validated (ValueError).
  registry().get(plugin);
  try {
    return il::component_from_yaml(json, kind, label, registry());
  } catch (const il::SpecErrors& e) {
    throw_value_error(e, label);
  }
}

py::dtype to_dtype(il::DType t) { return t == il::DType::UInt8 ? py::dtype::of<uint8_t>() : py::dtype::of<float>(); }

py::dict box_dict(const il::Box& box, const std::string& name) {
  py::dict d;
  if (!name.empty()) d["name"] = name;
  d["shape"] = py::tuple(py::cast(box.shape));
  d["dtype"] = il::dtype_name(box.dtype);
  py::array_t<float> low(box.shape), high(box.shape);
  float* lo = low.mutable_data();
  float* hi = high.mutable_data();
  for (int64_t i = 0; i < box.numel(); ++i) lo[i] = box.low_at(i), hi[i] = box.high_at(i);
  d["low"] = low;
  d["high"] = high;
  return d;
}

py::dict action_space_dict(const il::ActionSpace& space) {
  if (space.discrete) {
    py::dict d;
    d["discrete"] = true;
    d["n"] = space.n;
    return d;
  }
  py::dict d = box_dict(space.box);
  d["discrete"] = false;
  return d;
}

py::list observation_space_list(const il::ObservationSpace& space) {
  py::list l;
  for (const auto& p : space.parts) l.append(box_dict(p.box, p.name));
  return l;
}

py::array copy_part(const il::Box& box, const uint8_t* bytes) {
  py::array out(to_dtype(box.dtype), box.shape);
  std::memcpy(out.mutable_data(), bytes, box.bytes());
  return out;
}

namespace {

std::string shape_str(const py::array& a) {
  std::string s = "(";
  for (py::ssize_t i = 0; i < a.ndim(); ++i) s += (i ? ", " : "") + std::to_string(a.shape(i));
  return s + (a.ndim() == 1 ? ",)" : ")");
}

// A numeric array of the action(s), or ValueError naming what was given.
py::array numeric_array(py::handle action, const std::string& who) {
  py::array arr = py::array::ensure(action);
  if (!arr)
    throw py::value_error(who + ": action " + py::repr(action).cast<std::string>() + " is not a number or array");
  const char kind = arr.dtype().kind();
  if (kind != 'f' && kind != 'i' && kind != 'u' && kind != 'b')
    throw py::value_error(who + ": action has dtype " + py::str(arr.dtype()).cast<std::string>() +
                          ", expected float32 (or another numeric type)");
  return arr;
}

void check(const il::ActionSpace& space, std::span<const float> a, const std::string& who) {
  try {
    il::check_action(space, a, who);
  } catch (const il::Error& e) {
    throw py::value_error(e.what());
  }
}

}  // namespace

void convert_action(py::handle action, const il::ActionSpace& space, std::vector<float>& out, const std::string& who) {
  const auto dim = static_cast<std::size_t>(space.dim());
  if (space.discrete && PyLong_Check(action.ptr()) && !PyBool_Check(action.ptr())) {  // fast path: an int
    int overflow = 0;
    const long long v = PyLong_AsLongLongAndOverflow(action.ptr(), &overflow);
    out.assign(1, overflow ? (overflow > 0 ? 1e30f : -1e30f) : static_cast<float>(v));
    check(space, out, who);
    return;
  }
  py::array arr = numeric_array(action, who);
  auto f = py::array_t<float, py::array::c_style | py::array::forcecast>::ensure(arr);
  out.assign(f.data(), f.data() + f.size());
  if (out.size() == dim && arr.ndim() > 1)
    throw py::value_error(who + ": action has shape " + shape_str(arr) + ", expected " +
                          (space.discrete ? std::string("a scalar") : "(" + std::to_string(dim) + ",)") + " for " +
                          space.str());
  check(space, out, who);
}

void convert_actions(py::handle actions, const il::ActionSpace& space, int64_t n, std::vector<float>& out,
                     const std::string& who) {
  const int64_t dim = space.dim();
  py::array arr = numeric_array(actions, who);
  const bool ok_shape = space.discrete ? (arr.ndim() == 1 && arr.shape(0) == n) ||
                                             (arr.ndim() == 2 && arr.shape(0) == n && arr.shape(1) == 1)
                                       : arr.ndim() == 2 && arr.shape(0) == n && arr.shape(1) == dim;
  if (!ok_shape)
    throw py::value_error(
        who + ": actions have shape " + shape_str(arr) + ", expected " +
        (space.discrete ? "(" + std::to_string(n) + ",)" : "(" + std::to_string(n) + ", " + std::to_string(dim) + ")") +
        " for " + std::to_string(n) + " copies of " + space.str());
  auto f = py::array_t<float, py::array::c_style | py::array::forcecast>::ensure(arr);
  out.assign(f.data(), f.data() + f.size());
  for (int64_t i = 0; i < n; ++i)
    check(space, std::span<const float>(out).subspan(static_cast<std::size_t>(i * dim), static_cast<std::size_t>(dim)),
          who + " copy " + std::to_string(i));
}

py::object value_to_python(const il::Value& v) {
  return std::visit(
      [](const auto& x) -> py::object {
        using T = std::decay_t<decltype(x)>;
        if constexpr (std::is_same_v<T, std::monostate>)
          return py::none();
        else if constexpr (std::is_same_v<T, std::shared_ptr<il::ComponentSpec>>)
          return x ? py::object(py::str(il::component_to_yaml(*x))) : py::object(py::none());
        else
          return py::cast(x);
      },
      v);
}

namespace {

py::list plugins(bool load) {
  py::list out;
  std::vector<std::string> errors;
  if (!load) {
    for (const auto& n : registry().available()) out.append(n);
    return out;
  }
  for (const il::LoadedPlugin* p : registry().load_all(errors)) {
    py::dict d;
    d["name"] = p->name();
    d["kind"] = il::kind_name(p->kind());
    d["summary"] = p->descriptor->summary ? p->descriptor->summary : "";
    d["details"] = p->descriptor->details ? p->descriptor->details : "";
    d["file"] = p->file.string();
    d["outputs"] = p->outputs();
    py::list params;
    for (const auto& def : p->schema.params()) {
      py::dict q;
      q["name"] = def.name;
      q["type"] = il::type_name(def.type);
      q["default"] = value_to_python(def.default_value);
      q["required"] = def.required;
      q["doc"] = def.doc;
      q["expected"] = def.expected();
      q["min"] = def.min ? py::object(py::float_(*def.min)) : py::object(py::none());
      q["max"] = def.max ? py::object(py::float_(*def.max)) : py::object(py::none());
      q["choices"] = def.choices;
      q["unless_given"] = def.unless_given.empty() ? py::object(py::none()) : py::object(py::str(def.unless_given));
      params.append(q);
    }
    d["params"] = params;
    out.append(d);
  }
  for (const auto& e : errors) PyErr_WarnEx(PyExc_RuntimeWarning, ("il.plugins(): " + e).c_str(), 1);
  return out;
}

}  // namespace

}  // namespace il_python

PYBIND11_MODULE(_il, m) {
  namespace py = pybind11;
  using namespace il_python;
  m.doc() = "Compiled core of the il package: environments, vector environments and policies from plugins";
  m.attr("__version__") = IL_PY_VERSION;
  m.attr("BUILD_PLUGIN_DIR") = IL_PY_BUILD_PLUGIN_DIR;
  m.attr("BUILD_RUNNER") = IL_PY_BUILD_RUNNER;
  m.attr("INSTALL_PLUGIN_DIR") = IL_PY_INSTALL_PLUGIN_DIR;  // relative to the installed module's folder
  m.attr("INSTALL_RUNNER") = IL_PY_INSTALL_RUNNER;
  m.def("set_plugin_path", &set_plugin_path, py::arg("dirs"), "Replaces the plugin search path");
  m.def(
      "plugin_path",
      [] {
        std::vector<std::string> out;
        for (const auto& p : registry().search_path()) out.push_back(p.string());
        return out;
      },
      "The plugin search path");
  m.def("plugins", &plugins, py::arg("load") = true,
        "Plugins in the search path: names only (load=False) or dicts with kind, summary and parameter schema");
  m.def("hardware_threads", &il::hardware_threads);
  // The framework's statistics, so scripts report the same intervals as the runner's reports.
  m.def(
      "summarize",
      [](const std::vector<double>& x) {
        const il::Summary s = il::summarize(x);
        py::dict d;
        d["n"] = s.n, d["mean"] = s.mean, d["std"] = s.std, d["ci95_low"] = s.ci95_low, d["ci95_high"] = s.ci95_high;
        d["min"] = s.min, d["max"] = s.max;
        return d;
      },
      py::arg("values"),
      "n, mean, population std, min, max and the Student-t 95 % interval of the mean (n - 1 degrees of freedom)");
  m.def(
      "welch_difference",
      [](const std::vector<double>& a, const std::vector<double>& b) {
        const il::Difference w = il::welch_difference(a, b);
        py::dict d;
        d["diff"] = w.diff, d["ci95_low"] = w.lo, d["ci95_high"] = w.hi, d["dof"] = w.dof;
        return d;
      },
      py::arg("a"), py::arg("b"), "mean(a) - mean(b) with Welch's 95 % interval");
  bind_env(m);
  bind_policy(m);
}
