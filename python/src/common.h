// Shared pieces of the il._il extension: the plugin registry the module uses, error translation
// and conversions between the framework's spaces and Python values.
#pragma once
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <string>
#include <vector>

#include "il/error.h"
#include "il/observation.h"
#include "il/params.h"
#include "il/registry.h"
#include "il/spaces.h"
#include "il/spec.h"

namespace il_python {

namespace py = pybind11;

// The module's registry (set by il._il.set_plugin_path, which il/__init__.py calls on import).
il::PluginRegistry& registry();
void set_plugin_path(const std::vector<std::string>& dirs);

// A component from its JSON text ({"plugin": plugin, ...params}); parameter problems (unknown key,
// wrong type, out of range) raise ValueError with the framework's messages, a missing plugin
// RuntimeError.
il::ComponentSpec component_from_json(const std::string& plugin, const std::string& json, il::PluginKind kind,
                                      const std::string& label);

// Raises ValueError with the C++ message of a parameter/spec error.
[[noreturn]] void throw_value_error(const il::SpecErrors& e, const std::string& label);

py::dtype to_dtype(il::DType t);
// {"name", "shape", "dtype", "low", "high"} with low/high as full-shape arrays.
py::dict box_dict(const il::Box& box, const std::string& name = "");
py::dict action_space_dict(const il::ActionSpace& space);
py::list observation_space_list(const il::ObservationSpace& space);

// A fresh numpy array holding a copy of `bytes` laid out as `box`.
py::array copy_part(const il::Box& box, const uint8_t* bytes);

// Converts one action (Python number, sequence or array) into out (action_space.dim() floats),
// checking dtype, shape and values with il::check_action; raises ValueError with its message.
void convert_action(py::handle action, const il::ActionSpace& space, std::vector<float>& out, const std::string& who);
// Same for a batch of n actions: [n, dim] (continuous) or [n] (discrete).
void convert_actions(py::handle actions, const il::ActionSpace& space, int64_t n, std::vector<float>& out,
                     const std::string& who);

py::object value_to_python(const il::Value& v);

void bind_env(py::module_& m);
void bind_policy(py::module_& m);

}  // namespace il_python
