#include "component_yaml.h"

#include <charconv>
#include <string>

#include "il/error.h"

namespace il {

namespace {

std::string float_repr(double d);
void emit_value(YAML::Emitter& out, const Value& v);

}  // namespace

void detail::emit_component(YAML::Emitter& out, const ComponentSpec& c, bool cache) {
  out << YAML::BeginMap << YAML::Key << "plugin" << YAML::Value << c.plugin;
  if (cache) out << YAML::Key << "cache" << YAML::Value << true;
  for (const auto& [k, v] : c.params.values()) {
    if (std::holds_alternative<std::monostate>(v)) continue;
    out << YAML::Key << k << YAML::Value;
    emit_value(out, v);
  }
  out << YAML::EndMap;
}

namespace {

std::string float_repr(double d) {
  // Shortest text that round-trips, and always recognisable as a float.
  char buf[64];
  auto r = std::to_chars(buf, buf + sizeof buf, d);
  std::string s(buf, r.ptr);
  if (s.find_first_of(".eEn") == std::string::npos) s += ".0";
  return s;
}

void emit_value(YAML::Emitter& out, const Value& v) {
  std::visit(
      [&](const auto& x) {
        using T = std::decay_t<decltype(x)>;
        if constexpr (std::is_same_v<T, std::monostate>)
          out << YAML::Null;
        else if constexpr (std::is_same_v<T, bool>)
          out << (x ? "true" : "false");
        else if constexpr (std::is_same_v<T, int64_t>)
          out << x;
        else if constexpr (std::is_same_v<T, double>)
          out << float_repr(x);
        else if constexpr (std::is_same_v<T, std::string>)
          out << YAML::DoubleQuoted << x;
        else if constexpr (std::is_same_v<T, std::shared_ptr<ComponentSpec>>)
          detail::emit_component(out, *x);
        else if constexpr (std::is_same_v<T, std::vector<double>>) {
          out << YAML::Flow << YAML::BeginSeq;
          for (double e : x) out << float_repr(e);
          out << YAML::EndSeq;
        } else if constexpr (std::is_same_v<T, std::vector<std::string>>) {
          out << YAML::Flow << YAML::BeginSeq;
          for (const auto& e : x) out << YAML::DoubleQuoted << e;
          out << YAML::EndSeq;
        } else {
          out << YAML::Flow << YAML::BeginSeq;
          for (const auto& e : x) out << e;
          out << YAML::EndSeq;
        }
      },
      v);
}

}  // namespace

std::string component_to_yaml(const ComponentSpec& c) {
  YAML::Emitter out;
  detail::emit_component(out, c);
  return std::string(out.c_str()) + "\n";
}

std::vector<int64_t> parse_seeds(const std::string& text) {
  auto colon = text.find(':');
  auto num = [&](const std::string& s) {
    int64_t v = 0;
    auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
    if (ec != std::errc() || p != s.data() + s.size() || v < 0) throw Error("'" + text + "' is not a seed range");
    return v;
  };
  if (colon == std::string::npos) return {num(text)};
  int64_t a = num(text.substr(0, colon)), b = num(text.substr(colon + 1));
  if (b <= a) throw Error("seed range '" + text + "' is empty (need A < B)");
  if (b - a > 10000000) throw Error("seed range '" + text + "' is too large");
  std::vector<int64_t> v;
  for (int64_t s = a; s < b; ++s) v.push_back(s);
  return v;
}

}  // namespace il
