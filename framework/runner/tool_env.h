// Shared by the tool commands (trace, bench): the --param KEY=VALUE options that configure the
// environment a command creates, validated against the plugin's schema like a spec's env section.
#pragma once
#include <CLI/CLI.hpp>
#include <string>
#include <vector>

#include "il/error.h"
#include "il/registry.h"
#include "il/spec.h"

namespace tool {

inline void add_param_option(CLI::App* cmd, std::vector<std::string>& params) {
  cmd->add_option("--param,-p", params, "Environment parameter KEY=VALUE (repeatable), as in a spec's env section");
}

// {plugin: NAME, KEY: VALUE, ...} with defaults filled in; errors name the parameter.
inline il::ComponentSpec env_component(il::PluginRegistry& reg, const std::string& name,
                                       const std::vector<std::string>& params) {
  std::string yaml = "plugin: " + name + "\n";
  for (const auto& kv : params) {
    auto eq = kv.find('=');
    if (eq == std::string::npos || eq == 0) throw il::Error("--param " + kv + ": expected KEY=VALUE");
    yaml += kv.substr(0, eq) + ": " + kv.substr(eq + 1) + "\n";
  }
  return il::component_from_yaml(yaml, il::PluginKind::Env, "--param", reg);
}

}  // namespace tool
