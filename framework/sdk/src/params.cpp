#include "il/params.h"

#include <sstream>

namespace il {

const char* kind_name(PluginKind k) {
  switch (k) {
    case PluginKind::Env:
      return "environment";
    case PluginKind::Policy:
      return "policy";
    case PluginKind::Algorithm:
      return "algorithm";
    case PluginKind::Evaluator:
      return "evaluator";
    case PluginKind::Report:
      return "report";
  }
  return "unknown";
}

const char* type_name(ParamType t) {
  switch (t) {
    case ParamType::Bool:
      return "bool";
    case ParamType::Int:
      return "int";
    case ParamType::Float:
      return "float";
    case ParamType::String:
      return "string";
    case ParamType::IntList:
      return "list of int";
    case ParamType::FloatList:
      return "list of float";
    case ParamType::StringList:
      return "list of string";
    case ParamType::Seeds:
      return "seeds";
    case ParamType::Artifact:
      return "artifact";
    case ParamType::Component:
      return "component";
  }
  return "?";
}

static std::string num(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

std::string ParamDef::expected() const {
  std::string s;
  switch (type) {
    case ParamType::Bool:
      s = "a boolean (true/false)";
      break;
    case ParamType::Int:
      s = "an integer";
      break;
    case ParamType::Float:
      s = "a number";
      break;
    case ParamType::String:
      s = "a string";
      break;
    case ParamType::IntList:
      s = "a list of integers";
      break;
    case ParamType::FloatList:
      s = "a list of numbers";
      break;
    case ParamType::StringList:
      s = "a list of strings";
      break;
    case ParamType::Seeds:
      s = "seeds: 'A:B' (half-open range) or a list of non-negative integers";
      break;
    case ParamType::Artifact:
      s = "an artifact: '@stage/output' or a path to an existing file";
      break;
    case ParamType::Component:
      s = std::string("a ") + kind_name(component_kind) + " component {plugin: NAME, ...}";
      break;
  }
  if (min && max)
    s += " in [" + num(*min) + ", " + num(*max) + "]";
  else if (min)
    s += " >= " + num(*min);
  else if (max)
    s += " <= " + num(*max);
  if (!choices.empty()) {
    s += ", one of:";
    for (const auto& c : choices) s += " " + c;
  }
  return s;
}

Schema::Ref& Schema::Ref::default_plugin(const std::string& name) {
  d_.required = false;
  d_.default_value = name;
  return *this;
}
Schema::Ref& Schema::Ref::required() {
  d_.required = true;
  d_.default_value = std::monostate{};
  return *this;
}
Schema::Ref& Schema::Ref::optional() {
  d_.required = false;
  d_.optional_value = true;
  d_.default_value = std::monostate{};
  return *this;
}

Schema::Ref Schema::add(ParamDef d) {
  for (auto& e : defs_)
    if (e.name == d.name) throw Error("schema declares parameter '" + d.name + "' twice");
  defs_.push_back(std::move(d));
  return Ref(defs_.back());
}

#define IL_ADD(FN, TYPE, CTYPE)                                                        \
  Schema::Ref Schema::FN(const std::string& name, CTYPE def, const std::string& doc) { \
    ParamDef d;                                                                        \
    d.name = name;                                                                     \
    d.type = ParamType::TYPE;                                                          \
    d.doc = doc;                                                                       \
    d.default_value = def;                                                             \
    return add(std::move(d));                                                          \
  }
IL_ADD(add_bool, Bool, bool)
IL_ADD(add_int, Int, int64_t)
IL_ADD(add_float, Float, double)
IL_ADD(add_string, String, const std::string&)
IL_ADD(add_int_list, IntList, std::vector<int64_t>)
IL_ADD(add_float_list, FloatList, std::vector<double>)
IL_ADD(add_string_list, StringList, std::vector<std::string>)
#undef IL_ADD

Schema::Ref Schema::add_seeds(const std::string& name, const std::string& def, const std::string& doc) {
  ParamDef d;
  d.name = name;
  d.type = ParamType::Seeds;
  d.doc = doc;
  d.default_value = def;  // parsed when validated
  return add(std::move(d));
}

Schema::Ref Schema::add_artifact(const std::string& name, const std::string& doc) {
  ParamDef d;
  d.name = name;
  d.type = ParamType::Artifact;
  d.doc = doc;
  d.required = true;
  return add(std::move(d));
}

Schema::Ref Schema::add_component(const std::string& name, PluginKind kind, const std::string& doc) {
  ParamDef d;
  d.name = name;
  d.type = ParamType::Component;
  d.component_kind = kind;
  d.doc = doc;
  d.required = true;
  return add(std::move(d));
}

const ParamDef* Schema::find(const std::string& name) const {
  for (const auto& d : defs_)
    if (d.name == name) return &d;
  return nullptr;
}

std::vector<std::string> Schema::names() const {
  std::vector<std::string> n;
  for (const auto& d : defs_) n.push_back(d.name);
  return n;
}

bool Params::has(const std::string& key) const {
  auto it = values_.find(key);
  return it != values_.end() && !std::holds_alternative<std::monostate>(it->second);
}

const Value& Params::get(const std::string& key) const {
  auto it = values_.find(key);
  if (it == values_.end()) throw Error("parameter '" + key + "' was not declared in the plugin's schema");
  return it->second;
}

template <class T>
static const T& as(const Params& p, const std::string& key, const char* what) {
  const Value& v = p.get(key);
  if (auto x = std::get_if<T>(&v)) return *x;
  throw Error("parameter '" + key + "' is not " + what +
              (std::holds_alternative<std::monostate>(v) ? " (it is unset)" : ""));
}

bool Params::get_bool(const std::string& key) const { return as<bool>(*this, key, "a bool"); }
int64_t Params::get_int(const std::string& key) const { return as<int64_t>(*this, key, "an int"); }
double Params::get_float(const std::string& key) const {
  const Value& v = get(key);
  if (auto i = std::get_if<int64_t>(&v)) return static_cast<double>(*i);
  return as<double>(*this, key, "a float");
}
const std::string& Params::get_string(const std::string& key) const { return as<std::string>(*this, key, "a string"); }
std::vector<int64_t> Params::get_int_list(const std::string& key) const {
  return as<std::vector<int64_t>>(*this, key, "a list of int");
}
std::vector<double> Params::get_float_list(const std::string& key) const {
  const Value& v = get(key);
  if (auto i = std::get_if<std::vector<int64_t>>(&v)) return {i->begin(), i->end()};
  return as<std::vector<double>>(*this, key, "a list of float");
}
std::vector<std::string> Params::get_string_list(const std::string& key) const {
  return as<std::vector<std::string>>(*this, key, "a list of string");
}
const ComponentSpec& Params::get_component(const std::string& key) const {
  return *as<std::shared_ptr<ComponentSpec>>(*this, key, "a component");
}

std::vector<int64_t> Params::get_seeds(const std::string& key) const {
  const Value& v = get(key);
  if (auto s = std::get_if<std::string>(&v)) return parse_seeds(*s);
  return get_int_list(key);
}

void Params::set(const std::string& key, Value v, SourceLoc loc) {
  values_[key] = std::move(v);
  locs_[key] = std::move(loc);
}

const SourceLoc& Params::loc(const std::string& key) const {
  static const SourceLoc none;
  auto it = locs_.find(key);
  return it == locs_.end() ? none : it->second;
}

void require_one_of(const Params& p, const std::string& a, const std::string& b) {
  const bool has_a = p.has(a), has_b = p.has(b);
  if (has_a != has_b) return;
  throw Error("give exactly one of '" + a + "' or '" + b + "' (" + (has_a ? "both are set" : "neither is set") + ")");
}

}  // namespace il
