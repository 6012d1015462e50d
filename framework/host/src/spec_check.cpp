#include "spec_check.h"

#include <map>
#include <memory>

#include "il/env.h"
#include "il/policy.h"
#include "il/registry.h"
#include "il/rollout.h"
#include "il/spec.h"

namespace il::detail {

namespace {

// One env made for validation: its spaces, or why it could not be made.
struct Probe {
  std::shared_ptr<Env> env;
  std::string error;
};

// The registry's messages start with the component's location and key, which a SpecError adds.
std::string without_prefix(const std::string& msg, const ComponentSpec& c) {
  const std::string prefix = c.loc.str() + ": " + c.key_path + ": ";
  return msg.rfind(prefix, 0) == 0 ? msg.substr(prefix.size()) : msg;
}

std::string parts_offered(const ObservationSpace& obs) {
  std::string s;
  for (const auto& p : obs.parts) s += (s.empty() ? "" : ", ") + p.name + " " + p.box.str();
  return s;
}

// The env a stage acts in: its own `env` component, else the env of the earlier stage whose
// artifact it reads (e.g. bc reads @demos/dataset, recorded in demos' env).
const ComponentSpec* stage_env(const StageSpec& st, const std::map<std::string, const ComponentSpec*>& envs) {
  const Params& p = st.component.params;
  if (p.has("env"))
    if (auto c = std::get_if<std::shared_ptr<ComponentSpec>>(&p.get("env")); c && *c && (*c)->kind == PluginKind::Env)
      return c->get();
  for (const auto& [key, v] : p.values()) {
    auto s = std::get_if<std::string>(&v);
    if (!s || s->size() < 2 || (*s)[0] != '@') continue;
    auto it = envs.find(s->substr(1, s->find('/') - 1));
    if (it != envs.end() && it->second) return it->second;
  }
  return nullptr;
}

void check_policy(const ComponentSpec& pc, const StageSpec& st, const ComponentSpec& ec, Env& env, PluginRegistry& reg,
                  std::vector<SpecError>& errors) {
  // A component the spec does not write (a schema's default plugin) has no line: point at its stage.
  const bool defaulted = pc.loc.line < 0 && pc.loc.file.rfind("command line", 0) != 0;
  auto fail = [&](const std::string& msg) {
    errors.emplace_back(
        defaulted ? st.component.loc : pc.loc, pc.key_path,
        msg + (defaulted ? "; " + pc.key_path + " is not set in the spec, so it is the default {plugin: " + pc.plugin +
                               "}: set it to a policy for this env"
                         : ""));
  };
  const ObservationSpace& obs = env.observation_space();
  const ActionSpace& act = env.action_space();
  const std::string env_name = "env '" + ec.plugin + "' (" + ec.key_path + ")";
  std::shared_ptr<Policy> policy;
  try {
    policy = reg.create_as<Policy>(pc, CreateContext{&obs, &act, 0});
  } catch (const std::exception& e) {
    fail(without_prefix(e.what(), pc) + " [" + env_name + ": observation parts " + parts_offered(obs) + "; actions " +
         act.str() + "]");
    return;
  }
  const std::string part = policy->observation_part();
  if (!obs.find(part)) {
    fail("policy '" + pc.plugin + "' reads observation part '" + part + "', which " + env_name +
         " does not offer; its parts: " + parts_offered(obs) +
         (pc.params.has("observation")
              ? "; set " + pc.key_path + ".observation to one of them, or choose another policy"
              : "; choose a policy that reads one of them (`runner plugins` lists them)"));
    return;
  }
  try {
    ObservationBatch batch(obs, 1);
    Info info;
    env.request_parts({part});
    env.reset(0, batch.at(0), info);
    GuardedActions guarded;
    auto a = guarded.act(*policy, batch, static_cast<std::size_t>(act.dim()), true);
    check_action(act, a, ec.plugin);
  } catch (const std::exception& e) {
    fail(std::string("acting once on a reset observation of ") + env_name + ": " + e.what());
  }
}

}  // namespace

void check_spec_spaces(const ExperimentSpec& spec, PluginRegistry& reg) {
  std::vector<SpecError> errors;
  std::map<std::string, Probe> probes;  // by the env component's resolved text: one env per distinct spec
  std::map<std::string, const ComponentSpec*> envs;
  for (const auto& st : spec.stages) {
    const ComponentSpec* ec = stage_env(st, envs);
    envs[st.name] = ec;
    if (!ec) continue;
    auto [it, fresh] = probes.try_emplace(component_to_yaml(*ec));
    Probe& probe = it->second;
    if (fresh) {
      try {
        probe.env = reg.create_as<Env>(*ec);
      } catch (const std::exception& e) {
        probe.error = without_prefix(e.what(), *ec);
        errors.emplace_back(ec->loc, ec->key_path, probe.error);
      }
    }
    if (!probe.env) continue;
    for (const auto& [key, v] : st.component.params.values()) {
      auto c = std::get_if<std::shared_ptr<ComponentSpec>>(&v);
      if (c && *c && (*c)->kind == PluginKind::Policy) check_policy(**c, st, *ec, *probe.env, reg, errors);
    }
  }
  if (!errors.empty()) throw SpecErrors(std::move(errors));
}

}  // namespace il::detail
