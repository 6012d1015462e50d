// runner plugins [NAME]: every plugin the search path holds with its parameters, or one in full.
#include <cstdio>
#include <iostream>

#include "commands.h"
#include "il/registry.h"

using namespace il;

namespace {

std::string g_plugin_name;

std::string value_str(const Value& v) {
  return std::visit(
      [](const auto& x) -> std::string {
        using T = std::decay_t<decltype(x)>;
        if constexpr (std::is_same_v<T, std::monostate>)
          return "(required)";
        else if constexpr (std::is_same_v<T, bool>)
          return x ? "true" : "false";
        else if constexpr (std::is_same_v<T, int64_t>)
          return std::to_string(x);
        else if constexpr (std::is_same_v<T, double>) {
          char b[64];
          std::snprintf(b, sizeof b, "%g", x);
          return b;
        } else if constexpr (std::is_same_v<T, std::string>)
          return "\"" + x + "\"";
        else if constexpr (std::is_same_v<T, std::shared_ptr<ComponentSpec>>)
          return "{plugin: " + x->plugin + "}";
        else {
          std::string s = "[";
          for (std::size_t i = 0; i < x.size(); ++i) {
            if (i) s += ", ";
            if constexpr (std::is_same_v<T, std::vector<std::string>>)
              s += x[i];
            else
              s += std::to_string(x[i]);
          }
          return s + "]";
        }
      },
      v);
}

}  // namespace

void setup_plugins(CLI::App& cmd) { cmd.add_option("name", g_plugin_name, "A plugin to describe in full"); }

int run_plugins(const RunnerContext& context) {
  const std::string& name = g_plugin_name;
  PluginRegistry reg = context.registry();
  if (!name.empty()) {
    const LoadedPlugin& p = reg.get(name);
    const auto* d = p.descriptor;
    std::cout << d->name << " (" << kind_name(d->kind) << ") — " << (d->summary ? d->summary : "") << "\n";
    std::cout << "  file: " << p.file.string() << "\n";
    auto outs = p.outputs();
    if (!outs.empty()) {
      std::cout << "  outputs:";
      for (const auto& o : outs) std::cout << " " << o;
      std::cout << "\n";
    }
    std::cout << "\nparameters:\n";
    if (p.schema.params().empty()) std::cout << "  (none)\n";
    for (const auto& pd : p.schema.params()) {
      std::string def = pd.required                                                ? "required"
                        : std::holds_alternative<std::monostate>(pd.default_value) ? "optional"
                        : pd.type == ParamType::Component
                            ? "default {plugin: " + std::get<std::string>(pd.default_value) + "}"
                            : "default " + value_str(pd.default_value);
      if (!pd.unless_given.empty() && !pd.required) def += ", none when " + pd.unless_given + " is given";
      std::cout << "  " << pd.name << " (" << type_name(pd.type) << ", " << def << ")\n      " << pd.doc;
      ParamDef tmp = pd;
      std::string exp = tmp.expected();
      if (pd.min || pd.max || !pd.choices.empty()) std::cout << " [" << exp << "]";
      std::cout << "\n";
    }
    if (d->details) std::cout << "\n" << d->details << "\n";
    return 0;
  }
  std::vector<std::string> errors;
  auto all = reg.load_all(errors);
  for (auto kind :
       {PluginKind::Env, PluginKind::Policy, PluginKind::Algorithm, PluginKind::Evaluator, PluginKind::Report}) {
    std::cout << kind_name(kind) << "s:\n";
    int n = 0;
    for (const auto* p : all) {
      if (p->kind() != kind) continue;
      ++n;
      std::printf("  %-22s %s\n", p->name().c_str(), p->descriptor->summary ? p->descriptor->summary : "");
      for (const auto& pd : p->schema.params()) {
        std::string def = pd.required                                                ? "required"
                          : std::holds_alternative<std::monostate>(pd.default_value) ? "optional"
                          : pd.type == ParamType::Component ? std::get<std::string>(pd.default_value)
                                                            : value_str(pd.default_value);
        std::printf("      %-24s %-14s %-12s %s\n", pd.name.c_str(), type_name(pd.type), def.c_str(), pd.doc.c_str());
      }
    }
    if (n == 0) std::cout << "  (none)\n";
  }
  std::cout << "search path:";
  for (const auto& d : reg.search_path()) std::cout << " " << d.string();
  std::cout << "\n";
  for (const auto& e : errors) std::cerr << "warning: " << e << "\n";
  return errors.empty() ? 0 : 1;
}
