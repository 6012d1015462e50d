#include "il/checkpoint.h"

#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>

#include "il/files.h"
#include "il/registry.h"
#include "il/spec.h"

namespace il {

using nlohmann::json;
static const char* kFormat = "il-policy-checkpoint-1";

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
static std::vector<float> bounds_from(const json& a, float null_value) {
  std::vector<float> v;
  for (const auto& x : a) {
    if (x.is_null())
      v.push_back(null_value);
    else if (x.is_string())
      v.push_back(std::stof(x.get<std::string>()));
    else
      v.push_back(x.get<float>());
  }
  return v;
}
static json box_json(const Box& b) {
  return {
      {"shape", b.shape}, {"dtype", dtype_name(b.dtype)}, {"low", bounds_json(b.low)}, {"high", bounds_json(b.high)}};
}
static Box box_from(const json& j) {
  Box b;
  b.shape = j.at("shape").get<std::vector<int64_t>>();
  b.dtype = j.at("dtype").get<std::string>() == "uint8" ? DType::UInt8 : DType::Float32;
  b.low = bounds_from(j.at("low"), -std::numeric_limits<float>::infinity());
  b.high = bounds_from(j.at("high"), std::numeric_limits<float>::infinity());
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
  json j = json::parse(text);
  obs.parts.clear();
  for (const auto& p : j.at("observation_space"))
    obs.parts.push_back({p.at("name").get<std::string>(), box_from(p.at("box"))});
  const json& a = j.at("action_space");
  act.discrete = a.at("discrete").get<bool>();
  if (act.discrete)
    act.n = a.at("n").get<int64_t>();
  else
    act.box = box_from(a.at("box"));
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
  std::error_code ec;
  return std::filesystem::is_regular_file(dir / "policy.json", ec);
}

std::shared_ptr<Policy> load_policy(const std::filesystem::path& dir, PluginRegistry& registry) {
  const std::string d = dir.string();
  if (!std::filesystem::is_directory(dir)) throw Error(d + ": not a policy checkpoint (no such directory)");
  auto meta_path = dir / "policy.json";
  if (!std::filesystem::is_regular_file(meta_path)) throw Error(d + ": not a policy checkpoint (missing policy.json)");
  json meta;
  try {
    meta = json::parse(read_file(meta_path));
  } catch (const json::exception& e) {
    throw Error(meta_path.string() + ": corrupt checkpoint metadata: " + e.what());
  }
  if (!meta.is_object() || meta.value("format", "") != kFormat)
    throw Error(meta_path.string() + ": not a policy checkpoint of this framework (format '" +
                (meta.is_object() ? meta.value("format", "") : std::string()) + "', expected '" + kFormat + "')");
  ObservationSpace obs;
  ActionSpace act;
  ComponentSpec spec;
  try {
    spaces_from_json(meta.at("spaces").dump(), obs, act);
    spec =
        component_from_yaml(meta.at("component").get<std::string>(), PluginKind::Policy, meta_path.string(), registry);
  } catch (const SpecErrors&) {
    throw;
  } catch (const std::exception& e) {
    throw Error(meta_path.string() + ": corrupt checkpoint metadata: " + e.what());
  }
  CreateContext ctx{&obs, &act};
  auto policy = registry.create_as<Policy>(spec, ctx);
  try {
    policy->load(dir);
  } catch (const std::exception& e) {
    throw Error(d + ": cannot load the policy's weights: " + e.what());
  }
  return policy;
}

}  // namespace il
