// A plugin built for another ABI version: the loader must refuse it before using anything else.
#include "il/plugin.h"
namespace {
void describe(il::Schema&) {}
il::PluginObject* create(const il::Params&, const il::CreateContext&) { return nullptr; }
}  // namespace
extern "C" __attribute__((visibility("default"))) const il::PluginDescriptor* il_plugin_descriptor() {
  static const il::PluginDescriptor d{IL_PLUGIN_ABI_VERSION + 98,
                                      sizeof(il::PluginDescriptor),
                                      il::PluginKind::Env,
                                      "bad_abi",
                                      "",
                                      nullptr,
                                      describe,
                                      create,
                                      nullptr,
                                      nullptr};
  return &d;
}
