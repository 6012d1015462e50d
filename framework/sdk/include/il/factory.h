// Making plugin objects from components. Plugins see the framework's plugin loader only through
// PluginFactory (implemented by the host's PluginRegistry, il/registry.h), so the SDK does not
// depend on how or where plugins are found.
#pragma once
#include <memory>
#include <string>

#include "il/plugin.h"

namespace il {

class Env;

class PluginFactory {
 public:
  virtual ~PluginFactory();
  // Creates the object a component names; throws il::Error when the plugin is unknown or fails.
  virtual std::shared_ptr<PluginObject> create(const ComponentSpec& spec, const CreateContext& ctx) = 0;
  std::shared_ptr<PluginObject> create(const ComponentSpec& spec) { return create(spec, CreateContext{}); }
  // Same, as interface T (Env, Policy, Algorithm, Evaluator, ...); an object of another interface
  // is an il::Error naming the component.
  template <class T>
  std::shared_ptr<T> create_as(const ComponentSpec& spec, const CreateContext& ctx = {}) {
    auto t = std::dynamic_pointer_cast<T>(create(spec, ctx));
    if (!t) throw_wrong_interface(spec);
    return t;
  }
  // A component written as YAML ({plugin: NAME, ...}: a checkpoint's or a dataset's record, a
  // report's spec.yaml) checked against its plugin's schema, defaults filled in; file_label names
  // the source in errors (il::SpecErrors with file:line:col).
  virtual ComponentSpec parse_component(const std::string& yaml, PluginKind kind, const std::string& file_label) = 0;

 private:
  [[noreturn]] static void throw_wrong_interface(const ComponentSpec& spec);
};

// Makes environments of one spec; each env gets its own plugin instance.
class EnvFactory {
 public:
  EnvFactory(PluginFactory& plugins, ComponentSpec spec);
  std::shared_ptr<Env> make() const;
  const ComponentSpec& spec() const { return spec_; }
  // Spaces, read once from a probe env.
  const ObservationSpace& observation_space() const;
  const ActionSpace& action_space() const;

 private:
  PluginFactory* plugins_;
  ComponentSpec spec_;
  mutable std::shared_ptr<ObservationSpace> obs_;
  mutable std::shared_ptr<ActionSpace> act_;
};

}  // namespace il
