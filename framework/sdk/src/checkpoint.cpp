#include "il/checkpoint.h"

#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>

#include "il/error.h"
#include "il/factory.h"
#include "il/files.h"

namespace il {

using nlohmann::json;
static const char* kFormat = "il-policy-checkpoint-1";
static constexpr std::uintmax_t kMaxMetaBytes = 16u << 20;  // policy.json: spaces and the component, a few KB

// JSON has no infinities: non-finite bounds are written as the strings "inf", "-inf", "nan"
// (Python: float("inf")); a null (how older files store an infinite bound) reads as -inf in low, +inf in high.
static json bounds_json(const std::vector<float>& v) {
  json a = json::array();
  for (float x : v) {
    if (std::isfinite(x))
      a.push_back(x);
    else
      a.push_back(std::isnan(x) ? "nan" : (x > 0 ? "inf" : "-inf"));
  }
  return a;
}
// Reading spaces back checks everything a Box promises its users (numel() fits, low/high hold one
// entry or one per element, known dtype), so that a damaged or crafted file is an il::Error here
// and never an overflow or an out-of-range index later (fuzz_policy_json, fuzz_dataset).
static constexpr int64_t kMaxSpaceElements = int64_t{1} << 26;       // per part (256 MiB of float32)
static constexpr std::size_t kMaxSpaceBytes = std::size_t{1} << 28;  // all parts together

[[noreturn]] static void bad_space(const std::string& where, const std::string& what) {
  throw Error("spaces: " + where + ": " + what);
}
static const json& field(const json& j, const char* key, const std::string& where) {
  if (!j.is_object()) bad_space(where, "expected a JSON object");
  auto it = j.find(key);
  if (it == j.end()) bad_space(where, std::string("missing '") + key + "'");
  return *it;
}
static float bound_from(const json& x, float null_value, const std::string& where) {
  if (x.is_null()) return null_value;
  if (x.is_string()) {
    const auto& t = x.get_ref<const std::string&>();
    if (t == "inf" || t == "+inf" || t == "infinity") return std::numeric_limits<float>::infinity();
    if (t == "-inf" || t == "-infinity") return -std::numeric_limits<float>::infinity();
    if (t == "nan" || t == "-nan") return std::numeric_limits<float>::quiet_NaN();
    bad_space(where, "bound " + x.dump() + " is not a number, \"inf\", \"-inf\" or \"nan\"");
  }
  if (!x.is_number()) bad_space(where, "bound " + x.dump() + " is not a number");
  const double d = x.get<double>();
  if (std::fabs(d) > std::numeric_limits<float>::max()) bad_space(where, "bound " + x.dump() + " is outside float32");
  return static_cast<float>(d);
}
static std::vector<float> bounds_from(const json& a, float null_value, const std::string& where) {
  std::vector<float> v;
  if (a.is_array())
    for (const auto& x : a) v.push_back(bound_from(x, null_value, where));
  else
    v.push_back(bound_from(a, null_value, where));  // one value for every element
  return v;
}
static json box_json(const Box& b) {
  return {
      {"shape", b.shape}, {"dtype", dtype_name(b.dtype)}, {"low", bounds_json(b.low)}, {"high", bounds_json(b.high)}};
}
static Box box_from(const json& j, const std::string& where) {
  Box b;
  const json& shape = field(j, "shape", where);
  if (!shape.is_array() || shape.size() > 8) bad_space(where, "shape " + shape.dump() + " is not a list of 0-8 sizes");
  int64_t n = 1;
  for (const auto& d : shape) {
    if (!d.is_number_integer() || d.get<int64_t>() < 0 || d.get<int64_t>() > kMaxSpaceElements)
      bad_space(where,
                "shape " + shape.dump() + ": sizes must be integers in [0, " + std::to_string(kMaxSpaceElements) + "]");
    b.shape.push_back(d.get<int64_t>());
    n *= b.shape.back();  // no overflow: both factors are at most kMaxSpaceElements
    if (n > kMaxSpaceElements)
      bad_space(where, "shape " + shape.dump() + " has more than " + std::to_string(kMaxSpaceElements) + " elements");
  }
  const json& dtype = field(j, "dtype", where);
  if (dtype == "uint8")
    b.dtype = DType::UInt8;
  else if (dtype == "float32")
    b.dtype = DType::Float32;
  else
    bad_space(where, "dtype " + dtype.dump() + " is not \"uint8\" or \"float32\"");
  b.low = bounds_from(field(j, "low", where), -std::numeric_limits<float>::infinity(), where);
  b.high = bounds_from(field(j, "high", where), std::numeric_limits<float>::infinity(), where);
  for (const auto* v : {&b.low, &b.high})
    if (v->size() != 1 && v->size() != static_cast<std::size_t>(n))
      bad_space(where, "low and high must hold one value or one per element (" + std::to_string(n) + "), not " +
                           std::to_string(v->size()));
  return b;
}

std::string spaces_to_json(const ObservationSpace& obs, const ActionSpace& act) {
  json o = json::array();
  for (const auto& p : obs.parts) o.push_back({{"name", p.name}, {"box", box_json(p.box)}});
  json a =
      act.discrete ? json{{"discrete", true}, {"n", act.n}} : json{{"discrete", false}, {"box", box_json(act.box)}};
  return json{{"observation_space", o}, {"action_space", a}}.dump();
}

void spaces_from_json(const std::string& text, ObservationSpace& obs, ActionSpace& act) {
  json j = json::parse(text, nullptr, false);
  if (j.is_discarded()) throw Error("spaces: not valid JSON");
  ObservationSpace o;
  ActionSpace a;
  const json& parts = field(j, "observation_space", "the file");
  if (!parts.is_array()) bad_space("observation_space", "expected a list of parts");
  std::size_t bytes = 0;
  for (const auto& p : parts) {
    const json& name = field(p, "name", "observation_space part");
    if (!name.is_string() || name.get_ref<const std::string&>().empty())
      bad_space("observation_space", "part name " + name.dump() + " is not a non-empty string");
    const std::string where = "observation_space part '" + printable(name.get<std::string>()) + "'";
    if (o.find(name.get<std::string>())) bad_space(where, "named twice");
    o.parts.push_back({name.get<std::string>(), box_from(field(p, "box", where), where)});
    bytes += o.parts.back().box.bytes();
    if (bytes > kMaxSpaceBytes)
      bad_space("observation_space", "more than " + std::to_string(kMaxSpaceBytes) + " bytes per observation");
  }
  const json& as = field(j, "action_space", "the file");
  const json& discrete = field(as, "discrete", "action_space");
  if (!discrete.is_boolean()) bad_space("action_space", "'discrete' must be true or false");
  a.discrete = discrete.get<bool>();
  if (a.discrete) {
    const json& n = field(as, "n", "action_space");
    if (!n.is_number_integer() || n.get<int64_t>() < 1 || n.get<int64_t>() > (int64_t{1} << 24))
      bad_space("action_space", "n " + n.dump() + " is not an integer in [1, 2^24]");
    a.n = n.get<int64_t>();
  } else {
    a.box = box_from(field(as, "box", "action_space"), "action_space");
    if (a.box.dtype != DType::Float32) bad_space("action_space", "continuous actions are float32");
  }
  obs = std::move(o);
  act = std::move(a);
}

void save_policy(const Policy& policy, const std::filesystem::path& dir, const ObservationSpace& obs,
                 const ActionSpace& act) {
  AtomicFile out(dir);
  std::filesystem::create_directories(out.temp_path());
  policy.save(out.temp_path());
  json meta = {{"format", kFormat},
               {"plugin", policy.component().plugin},
               {"component", component_to_yaml(policy.component())},
               {"spaces", json::parse(spaces_to_json(obs, act))}};
  write_file_atomic(out.temp_path() / "policy.json", meta.dump(2) + "\n");
  out.commit();
}

bool is_policy_checkpoint(const std::filesystem::path& dir) {
  // A policy.json that is not a regular file (a FIFO, a device, a loop) still marks a checkpoint:
  // load_policy then says what is wrong with it.
  return entry_exists(dir / "policy.json");
}

std::shared_ptr<Policy> load_policy(const std::filesystem::path& dir, PluginFactory& plugins) {
  const std::string d = dir.string();
  std::error_code ec;
  if (const std::string kind = special_file_kind(dir); !kind.empty() && kind != "a directory")
    throw Error(d + ": not a policy checkpoint (it is " + kind + ", not a directory)");
  if (!std::filesystem::is_directory(dir, ec)) throw Error(d + ": not a policy checkpoint (no such directory)");
  auto meta_path = dir / "policy.json";
  if (!entry_exists(meta_path)) throw Error(d + ": not a policy checkpoint (missing policy.json)");
  json meta;
  try {
    meta = json::parse(read_file(meta_path, kMaxMetaBytes));
  } catch (const json::exception& e) {
    throw Error(meta_path.string() + ": corrupt checkpoint metadata: " + e.what());
  }
  // The tag is read without json::value(), which throws type_error when "format" is not a string.
  const bool tagged = meta.is_object() && meta.contains("format") && meta["format"].is_string();
  const std::string format = tagged ? meta["format"].get<std::string>() : std::string();
  if (format != kFormat)
    throw Error(meta_path.string() + ": not a policy checkpoint of this framework (format '" + printable(format) +
                "', expected '" + kFormat + "')");
  ObservationSpace obs;
  ActionSpace act;
  ComponentSpec spec;
  try {
    spaces_from_json(meta.at("spaces").dump(), obs, act);
    spec = plugins.parse_component(meta.at("component").get<std::string>(), PluginKind::Policy, meta_path.string());
  } catch (const SpecErrors&) {
    throw;
  } catch (const std::exception& e) {
    throw Error(meta_path.string() + ": corrupt checkpoint metadata: " + e.what());
  }
  CreateContext ctx{&obs, &act};
  auto policy = plugins.create_as<Policy>(spec, ctx);
  try {
    policy->load(dir);
  } catch (const std::exception& e) {
    throw Error(d + ": cannot load the policy's weights: " + e.what());
  }
  return policy;
}

}  // namespace il
