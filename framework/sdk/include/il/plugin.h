// The plugin ABI. Every plugin library exports exactly one C-linkage function,
// `il_plugin_descriptor`, returning a descriptor that starts with the ABI version and its own
// size, so the loader can reject a library built against another framework before touching
// anything else. Plugins are C++ and are built against the same framework headers; the version
// number changes whenever these interfaces change (framework/abi.lock makes the build check it).
#pragma once
#include <cstdint>

#include "il/params.h"
#include "il/spaces.h"

#define IL_PLUGIN_ABI_VERSION 7u
#define IL_PLUGIN_ENTRY_SYMBOL "il_plugin_descriptor"

namespace il {

// Base of every object a plugin creates; the loader keeps the library loaded while one lives.
class PluginObject {
 public:
  virtual ~PluginObject();
  // Set by the loader: the plugin that made this object and its parameters (checkpoints use them
  // to recreate the object).
  const ComponentSpec& component() const { return component_; }
  void set_component(ComponentSpec c) { component_ = std::move(c); }

 private:
  ComponentSpec component_;
};

// What a factory receives besides its parameters. Policies get the spaces they act in.
struct CreateContext {
  const ObservationSpace* observation_space = nullptr;
  const ActionSpace* action_space = nullptr;
  // Seeds everything random about the new object (e.g. a network's initial weights). A stage
  // derives it from its own seed (StageContext::make_policy), so a run is reproducible.
  uint64_t seed = 0;
};

struct PluginDescriptor {
  uint32_t abi_version;      // IL_PLUGIN_ABI_VERSION
  uint32_t descriptor_size;  // sizeof(PluginDescriptor)
  PluginKind kind;
  const char* name;     // must equal the library's file name libil_<name>.so
  const char* summary;  // one line
  const char* details;  // longer documentation (e.g. an observation layout); may be null
  void (*describe)(Schema& schema);
  PluginObject* (*create)(const Params& params, const CreateContext& ctx);
  const char* const* outputs;  // artifacts a stage of this plugin produces (null-terminated); may be null
  // Cross-parameter checks run at validation time (before anything runs); throw il::Error with
  // a message saying what is expected. May be null.
  void (*validate)(const Params& params);
};

}  // namespace il

extern "C" {
typedef const il::PluginDescriptor* (*il_plugin_entry_fn)();
}

// Defines the entry point. IL_PLUGIN_NAME is set by il_add_plugin() from the target name, so the
// name a user writes in a spec is the library's name.
//   IL_PLUGIN(il::PluginKind::Env, "A 2-D point mass", details_or_nullptr, describe_fn, create_fn, outputs_or_nullptr)
#define IL_PLUGIN(KIND, SUMMARY, DETAILS, DESCRIBE, CREATE, OUTPUTS) \
  IL_PLUGIN_V(KIND, SUMMARY, DETAILS, DESCRIBE, CREATE, OUTPUTS, nullptr)
#define IL_PLUGIN_V(KIND, SUMMARY, DETAILS, DESCRIBE, CREATE, OUTPUTS, VALIDATE)                           \
  extern "C" __attribute__((visibility("default"))) const ::il::PluginDescriptor* il_plugin_descriptor() { \
    static const ::il::PluginDescriptor d{IL_PLUGIN_ABI_VERSION,                                           \
                                          sizeof(::il::PluginDescriptor),                                  \
                                          KIND,                                                            \
                                          IL_PLUGIN_NAME,                                                  \
                                          SUMMARY,                                                         \
                                          DETAILS,                                                         \
                                          DESCRIBE,                                                        \
                                          CREATE,                                                          \
                                          OUTPUTS,                                                         \
                                          VALIDATE};                                                       \
    return &d;                                                                                             \
  }
