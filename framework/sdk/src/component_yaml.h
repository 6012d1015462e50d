// Emitting a component as YAML: component_to_yaml (il/params.h) and the host's resolved spec
// (il/spec.h) write components the same way, so a checkpoint's policy and a spec.yaml agree.
// Internal to the framework (il_sdk and il_host); plugins call component_to_yaml.
#pragma once
#include <yaml-cpp/yaml.h>

#include "il/params.h"

namespace il::detail {

// {plugin: NAME, [cache: true,] param: value, ...}; unset optional parameters are left out.
void emit_component(YAML::Emitter& out, const ComponentSpec& c, bool cache = false);

}  // namespace il::detail
