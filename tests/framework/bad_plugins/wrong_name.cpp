// A plugin whose descriptor names another plugin than its file does.
#include "il/plugin.h"
namespace {
void describe(il::Schema&) {}
il::PluginObject* create(const il::Params&, const il::CreateContext&) { return nullptr; }
}  // namespace
#define IL_PLUGIN_NAME "something_else"
IL_PLUGIN(il::PluginKind::Env, "misnamed", nullptr, describe, create, nullptr)
