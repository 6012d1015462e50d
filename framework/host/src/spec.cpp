#include "il/spec.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <map>
#include <set>
#include <sstream>

#include "component_yaml.h"
#include "il/files.h"
#include "il/registry.h"
#include "log_sinks.h"
#include "spec_check.h"
#include "spec_compose.h"

namespace il {

namespace {

const std::vector<std::string> kTopLevel = {"experiment", "description", "seed",   "threads", "results_dir",
                                            "logging",    "env",         "stages", "compare", "report_sections"};

// Validation state for one spec: the file label, the override provenance and collected errors.
struct Validator {
  std::string file;
  std::map<std::string, std::string> overridden;  // key path -> override text
  std::vector<SpecError> errors;
  PluginRegistry& reg;
  // Stages seen so far (name -> outputs), for "@stage/output" references.
  std::vector<std::pair<std::string, std::vector<std::string>>> earlier_stages;
  std::vector<std::string> all_stages;
  std::vector<std::string> invalid_stages;                   // stages whose own section had errors
  const std::map<std::string, SourceLoc>* origin = nullptr;  // key path -> file, with includes

  SourceLoc loc(const YAML::Node& n, const std::string& key_path) const {
    for (std::string p = key_path;;) {
      auto it = overridden.find(p);
      if (it != overridden.end()) return SourceLoc{"command line override '" + it->second + "'", -1, -1};
      auto dot = p.rfind('.');
      if (dot == std::string::npos) break;
      p = p.substr(0, dot);
    }
    SourceLoc l{file, -1, -1};
    bool exact = false;
    const SourceLoc* o = origin ? detail::origin_of(*origin, key_path, &exact) : nullptr;
    if (o && !o->file.empty()) l.file = o->file;  // the included file that holds the value
    if (n.IsDefined() && n.Mark().line >= 0) {
      l.line = n.Mark().line + 1;
      l.column = n.Mark().column + 1;
    } else if (o && exact) {  // a mapping copied while merging: its position in its file
      l.line = o->line;
      l.column = o->column;
    }
    return l;
  }
  void error(const YAML::Node& n, const std::string& key_path, const std::string& msg) {
    errors.emplace_back(loc(n, key_path), key_path, msg);
  }

  static std::string join(const std::string& a, const std::string& b) { return a.empty() ? b : a + "." + b; }
  static std::string shown(const YAML::Node& n) {
    if (n.IsScalar()) return "'" + printable(n.Scalar()) + "'";  // a newline or NUL shown, not printed
    if (n.IsSequence()) return "a list";
    if (n.IsMap()) return "a mapping";
    return "nothing";
  }

  std::optional<int64_t> to_int(const YAML::Node& n) {
    if (!n.IsScalar()) return std::nullopt;
    const std::string& s = n.Scalar();
    int64_t v = 0;
    auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
    if (ec != std::errc() || p != s.data() + s.size()) return std::nullopt;
    return v;
  }
  std::optional<double> to_float(const YAML::Node& n) {
    if (!n.IsScalar()) return std::nullopt;
    const std::string& s = n.Scalar();
    if (s.empty()) return std::nullopt;
    char* end = nullptr;
    double v = std::strtod(s.c_str(), &end);
    if (end != s.c_str() + s.size() || !std::isfinite(v)) return std::nullopt;
    return v;
  }
  std::optional<bool> to_bool(const YAML::Node& n) {
    if (!n.IsScalar()) return std::nullopt;
    const std::string& s = n.Scalar();
    if (s == "true" || s == "True" || s == "yes") return true;
    if (s == "false" || s == "False" || s == "no") return false;
    return std::nullopt;
  }

  bool check_range(const ParamDef& d, double v, const YAML::Node& n, const std::string& kp) {
    if ((d.min && v < *d.min) || (d.max && v > *d.max)) {
      error(n, kp, "expected " + d.expected() + ", got " + shown(n));
      return false;
    }
    return true;
  }

  Value value(const ParamDef& d, const YAML::Node& n, const std::string& kp) {
    auto bad = [&]() -> Value {
      error(n, kp, "expected " + d.expected() + ", got " + shown(n));
      return std::monostate{};
    };
    switch (d.type) {
      case ParamType::Bool: {
        auto b = to_bool(n);
        return b ? Value(*b) : bad();
      }
      case ParamType::Int: {
        auto i = to_int(n);
        if (!i) return bad();
        return check_range(d, static_cast<double>(*i), n, kp) ? Value(*i) : Value();
      }
      case ParamType::Float: {
        auto f = to_float(n);
        if (!f) return bad();
        return check_range(d, *f, n, kp) ? Value(*f) : Value();
      }
      case ParamType::String: {
        if (!n.IsScalar()) return bad();
        if (!d.choices.empty() && std::find(d.choices.begin(), d.choices.end(), n.Scalar()) == d.choices.end()) {
          std::string near = closest_match(n.Scalar(), d.choices);
          error(n, kp,
                "expected " + d.expected() + ", got " + shown(n) +
                    (near.empty() ? "" : " (did you mean '" + near + "'?)"));
          return std::monostate{};
        }
        return n.Scalar();
      }
      case ParamType::IntList:
      case ParamType::FloatList:
      case ParamType::StringList: {
        if (!n.IsSequence()) return bad();
        std::vector<int64_t> iv;
        std::vector<double> fv;
        std::vector<std::string> sv;
        for (std::size_t i = 0; i < n.size(); ++i) {
          const YAML::Node e = n[i];
          std::string ekp = kp + "[" + std::to_string(i) + "]";
          if (d.type == ParamType::IntList) {
            auto x = to_int(e);
            if (!x) return bad();
            if (!check_range(d, static_cast<double>(*x), e, ekp)) return std::monostate{};
            iv.push_back(*x);
          } else if (d.type == ParamType::FloatList) {
            auto x = to_float(e);
            if (!x) return bad();
            if (!check_range(d, *x, e, ekp)) return std::monostate{};
            fv.push_back(*x);
          } else {
            if (!e.IsScalar()) return bad();
            sv.push_back(e.Scalar());
          }
        }
        if (d.type == ParamType::IntList) return iv;
        if (d.type == ParamType::FloatList) return fv;
        return sv;
      }
      case ParamType::Seeds: {
        if (n.IsScalar()) {
          try {
            parse_seeds(n.Scalar());
          } catch (const std::exception& e) {
            error(n, kp, std::string(e.what()) + "; expected " + d.expected());
            return std::monostate{};
          }
          return n.Scalar();
        }
        if (!n.IsSequence()) return bad();
        std::vector<int64_t> iv;
        for (std::size_t i = 0; i < n.size(); ++i) {
          auto x = to_int(n[i]);
          if (!x || *x < 0) return bad();
          iv.push_back(*x);
        }
        return iv;
      }
      case ParamType::Artifact: {
        if (!n.IsScalar() || n.Scalar().empty()) return bad();
        check_artifact(n.Scalar(), n, kp);
        return n.Scalar();
      }
      case ParamType::Component: {
        auto c = component(n, d.component_kind, kp);
        return c ? Value(c) : Value();
      }
    }
    return bad();
  }

  void check_artifact(const std::string& ref, const YAML::Node& n, const std::string& kp) {
    if (ref[0] != '@') {
      std::error_code ec;
      if (!fs::exists(ref, ec))
        error(n, kp,
              "file '" + ref +
                  "' does not exist (paths are relative to the current directory; use '@stage/output' for an artifact "
                  "of this run)");
      return;
    }
    std::string body = ref.substr(1);
    std::string stage = body, out;
    if (auto slash = body.find('/'); slash != std::string::npos)
      stage = body.substr(0, slash), out = body.substr(slash + 1);
    for (const auto& [name, outputs] : earlier_stages) {
      if (name != stage) continue;
      if (std::find(invalid_stages.begin(), invalid_stages.end(), name) != invalid_stages.end())
        return;  // already reported
      if (out.empty()) {
        if (outputs.size() != 1) {
          std::string list;
          for (const auto& o : outputs) list += " @" + stage + "/" + o;
          error(n, kp, "stage '" + stage + "' has " + std::to_string(outputs.size()) + " outputs; name one:" + list);
        }
      } else if (std::find(outputs.begin(), outputs.end(), out) == outputs.end()) {
        std::string list;
        for (const auto& o : outputs) list += " " + o;
        std::string near = closest_match(out, outputs);
        error(n, kp,
              "stage '" + stage + "' has no output '" + out + "'" +
                  (near.empty() ? "" : " (did you mean '" + near + "'?)") +
                  "; its outputs:" + (list.empty() ? " none" : list));
      }
      return;
    }
    bool later = std::find(all_stages.begin(), all_stages.end(), stage) != all_stages.end();
    std::vector<std::string> names;
    for (const auto& s : earlier_stages) names.push_back(s.first);
    std::string near = closest_match(stage, names);
    error(n, kp,
          later ? "refers to stage '" + stage + "', which runs later; an input must come from an earlier stage"
                : "refers to unknown stage '" + stage + "'" + (near.empty() ? "" : " (did you mean '" + near + "'?)"));
  }

  // Validates {plugin: NAME, params...} against NAME's schema.
  std::shared_ptr<ComponentSpec> component(const YAML::Node& n, PluginKind kind, const std::string& kp,
                                           const Params* inherited = nullptr, bool stage_level = false) {
    if (!n.IsMap()) {
      error(n, kp, std::string("expected a ") + kind_name(kind) + " component {plugin: NAME, ...}, got " + shown(n));
      return nullptr;
    }
    const YAML::Node pn = n["plugin"];
    if (!pn || !pn.IsScalar()) {
      error(n, kp, std::string("missing 'plugin:' naming the ") + kind_name(kind) + " plugin");
      return nullptr;
    }
    const LoadedPlugin* p = nullptr;
    try {
      p = &reg.get(pn.Scalar());
    } catch (const std::exception& e) {
      error(pn, join(kp, "plugin"), e.what());
      return nullptr;
    }
    bool kind_ok = p->kind() == kind || (kind == PluginKind::Algorithm && p->kind() == PluginKind::Evaluator);
    if (!kind_ok) {
      error(pn, join(kp, "plugin"),
            "plugin '" + pn.Scalar() + "' is a " + kind_name(p->kind()) + ", expected a " +
                (kind == PluginKind::Algorithm ? std::string("algorithm or evaluator") : kind_name(kind)));
      return nullptr;
    }
    auto c = std::make_shared<ComponentSpec>();
    c->plugin = pn.Scalar();
    c->kind = p->kind();
    c->key_path = kp;
    c->loc = loc(n, kp);
    std::size_t errors_before = errors.size();
    for (auto it = n.begin(); it != n.end(); ++it) {
      if (!it->first.IsScalar()) {  // `{[a]: 1}`: as<std::string>() would throw YAML::BadConversion
        error(it->first, kp, "a parameter name must be a plain key, got " + shown(it->first));
        continue;
      }
      std::string key = it->first.Scalar();
      if (key == "plugin" || (stage_level && key == "cache")) continue;
      if (!p->schema.find(key)) {
        std::string near = closest_match(key, p->schema.names());
        std::string known;
        for (const auto& k : p->schema.names()) known += " " + k;
        error(it->first, join(kp, key),
              "unknown parameter for plugin '" + c->plugin + "'" +
                  (near.empty() ? "" : " (did you mean '" + near + "'?)") +
                  "; its parameters:" + (known.empty() ? " none" : known));
      }
    }
    for (const auto& d : p->schema.params()) {
      std::string pkp = join(kp, d.name);
      const YAML::Node v = n[d.name];
      const bool replaced = !d.unless_given.empty() && n[d.unless_given] && !n[d.unless_given].IsNull();
      if (v && !v.IsNull() && replaced) {
        error(v, pkp,
              "give '" + d.name + "' or '" + d.unless_given + "', not both (" + d.unless_given + " replaces " + d.name +
                  ")");
      } else if (v && !v.IsNull()) {
        c->params.set(d.name, value(d, v, pkp), loc(v, pkp));
      } else if (replaced) {
        c->params.set(d.name, std::monostate{}, {});
      } else if (inherited && inherited->has(d.name)) {
        c->params.set(d.name, inherited->get(d.name), inherited->loc(d.name));
      } else if (d.type == ParamType::Component && std::holds_alternative<std::string>(d.default_value)) {
        YAML::Node def;
        def["plugin"] = std::get<std::string>(d.default_value);
        c->params.set(d.name, value(d, def, pkp), loc(n, kp));
      } else if (!std::holds_alternative<std::monostate>(d.default_value)) {
        c->params.set(d.name, d.default_value, SourceLoc{"default", -1, -1});
      } else if (d.required) {
        error(n, pkp, "missing required parameter (" + d.expected() + (d.doc.empty() ? "" : ": " + d.doc) + ")");
      } else {
        c->params.set(d.name, std::monostate{}, {});
      }
    }
    if (errors.size() == errors_before && p->descriptor->validate) {
      try {
        p->descriptor->validate(c->params);
      } catch (const std::exception& e) {
        error(n, kp, e.what());
      }
    }
    return c;
  }
};

void apply_override(YAML::Node& root, const Override& o) {
  YAML::Node cur = root;
  for (std::size_t i = 0; i + 1 < o.path.size(); ++i) {
    YAML::Node next = cur[o.path[i]];
    if (!next.IsDefined() || next.IsNull()) {
      if (o.remove) return;
      cur[o.path[i]] = YAML::Node(YAML::NodeType::Map);
      next.reset(cur[o.path[i]]);
    } else if (!next.IsMap()) {
      throw SpecErrors({SpecError(SourceLoc{"command line override '" + o.text + "'", -1, -1}, o.path[i],
                                  "cannot set a key inside a value that is not a mapping")});
    }
    cur.reset(next);  // rebind: plain `cur = next` would overwrite cur's node (yaml-cpp semantics)
  }
  if (o.remove) {
    cur.remove(o.path.back());
    return;
  }
  YAML::Node v;
  try {
    v = YAML::Load(o.value);
  } catch (const YAML::Exception& e) {
    throw SpecErrors(
        {SpecError(SourceLoc{"command line override '" + o.text + "'", -1, -1}, "", "malformed value: " + e.msg)});
  }
  cur[o.path.back()] = v;
}

}  // namespace

bool is_plain_name(const std::string& name) {
  if (name.empty() || name.size() > 100 || name[0] == '.' || name[0] == '-') return false;
  for (unsigned char c : name)
    if (!std::isalnum(c) && c != '_' && c != '.' && c != '-') return false;
  return true;
}

Override parse_override(const std::string& arg) {
  Override o;
  o.text = arg;
  for (unsigned char c : arg)
    if (c < 0x20 || c == 0x7f)
      throw Error("override '" + printable(arg) + "': control characters (newline, NUL, ...) are not allowed");
  std::string key;
  if (!arg.empty() && arg[0] == '~') {
    o.remove = true;
    key = arg.substr(1);
  } else {
    auto eq = arg.find('=');
    if (eq == std::string::npos || eq == 0)
      throw Error("override '" + arg + "': expected KEY=VALUE (e.g. bc.epochs=5) or ~KEY to delete a key");
    key = arg.substr(0, eq);
    o.value = arg.substr(eq + 1);
    if (!key.empty() && key[0] == '+') key = key.substr(1);  // Hydra's "add a key" marker
  }
  std::stringstream ss(key);
  std::string part;
  while (std::getline(ss, part, '.')) {
    if (part.empty()) throw Error("override '" + arg + "': empty key component in '" + key + "'");
    o.path.push_back(part);
  }
  if (o.path.empty()) throw Error("override '" + arg + "': missing key");
  return o;
}

const StageSpec* ExperimentSpec::stage(const std::string& name) const {
  for (const auto& s : stages)
    if (s.name == name) return &s;
  return nullptr;
}

ExperimentSpec load_spec(const fs::path& file, const std::vector<std::string>& overrides, PluginRegistry& registry) {
  std::string text;
  try {
    text = read_file(file, detail::kMaxSpecBytes);
  } catch (const std::exception& e) {
    throw SpecErrors(
        {SpecError(SourceLoc{file.string(), -1, -1}, "", std::string("cannot read the spec: ") + e.what())});
  }
  ExperimentSpec spec = parse_spec(text, file.string(), overrides, registry);
  detail::check_spec_spaces(spec, registry);  // policies against their envs (needs the plugins' objects)
  return spec;
}

ExperimentSpec parse_spec(const std::string& yaml, const std::string& file_label,
                          const std::vector<std::string>& overrides, PluginRegistry& registry) {
  // Includes resolve against the folder of the file that names them.
  detail::ComposedSpec composed = detail::compose_spec(yaml, file_label, fs::path(file_label).parent_path());
  YAML::Node root = composed.root;
  if (root.IsNull()) root = YAML::Node(YAML::NodeType::Map);
  if (!root.IsMap())
    throw SpecErrors(
        {SpecError(SourceLoc{file_label, 1, 1}, "", "the spec must be a mapping (experiment:, env:, stages:, ...)")});
  Validator v{file_label, {}, {}, registry, {}, {}, {}, &composed.origin};
  ExperimentSpec spec;
  spec.file = file_label;
  spec.includes = composed.includes;
  spec.overrides = overrides;
  for (const auto& text : overrides) {
    Override o;
    try {
      o = parse_override(text);
    } catch (const Error& e) {
      throw SpecErrors({SpecError(SourceLoc{"command line", -1, -1}, "", e.what())});
    }
    apply_override(root, o);
    std::string kp;
    for (const auto& p : o.path) kp = Validator::join(kp, p);
    v.overridden[kp] = text;
  }

  auto scalar = [&](const char* key, auto&& fn) {
    YAML::Node n = root[key];
    if (n && !n.IsNull()) fn(n);
  };
  YAML::Node exp = root["experiment"];
  if (!exp || !exp.IsScalar() || exp.Scalar().empty()) {
    v.error(root, "experiment",
            "missing the experiment name (a string; the run goes to results/<experiment>/<run-id>)");
  } else {
    spec.experiment = exp.Scalar();
    if (!is_plain_name(spec.experiment))
      v.error(exp, "experiment",
              "expected a plain name (1-100 of A-Z a-z 0-9 _ . -, not starting with '.' or '-'): it names the "
              "results directory, got " +
                  Validator::shown(exp));
  }
  scalar("description", [&](const YAML::Node& n) { spec.description = n.IsScalar() ? n.Scalar() : ""; });
  scalar("seed", [&](const YAML::Node& n) {
    auto s = v.to_int(n);
    if (!s || *s < 0)
      v.error(n, "seed", "expected a non-negative integer, got " + Validator::shown(n));
    else
      spec.seed = *s;
  });
  scalar("threads", [&](const YAML::Node& n) {
    auto s = v.to_int(n);
    if (!s || *s < 0 || *s > 256)
      v.error(n, "threads", "expected an integer in [0, 256] (0: all cores), got " + Validator::shown(n));
    else
      spec.threads = *s;
  });
  scalar("results_dir", [&](const YAML::Node& n) {
    if (!n.IsScalar())
      v.error(n, "results_dir", "expected a directory path, got " + Validator::shown(n));
    else
      spec.results_dir = n.Scalar();
  });
  spec.logging = detail::log_sink_names();
  scalar("logging", [&](const YAML::Node& n) {
    const auto& names = detail::log_sink_names();
    std::string known;
    for (const auto& k : names) known += " " + k;
    if (!n.IsSequence()) {
      v.error(n, "logging", "expected a list of log sinks (some of:" + known + "), got " + Validator::shown(n));
      return;
    }
    std::vector<std::string> chosen;
    for (std::size_t i = 0; i < n.size(); ++i) {
      const YAML::Node e = n[i];
      const std::string kp = "logging[" + std::to_string(i) + "]";
      if (!e.IsScalar()) {
        v.error(e, kp, "expected a log sink name (one of:" + known + "), got " + Validator::shown(e));
      } else if (std::find(names.begin(), names.end(), e.Scalar()) == names.end()) {
        std::string near = closest_match(e.Scalar(), names);
        v.error(e, kp,
                "unknown log sink " + Validator::shown(e) + (near.empty() ? "" : " (did you mean '" + near + "'?)") +
                    "; the sinks:" + known);
      } else if (std::find(chosen.begin(), chosen.end(), e.Scalar()) != chosen.end()) {
        v.error(e, kp, "log sink '" + e.Scalar() + "' is listed twice");
      } else {
        chosen.push_back(e.Scalar());
      }
    }
    if (chosen.size() == n.size() && std::find(chosen.begin(), chosen.end(), "jsonl") == chosen.end())
      v.error(n, "logging",
              "'jsonl' cannot be left out: reports, `runner resume` and il.read_metrics read metrics.jsonl (csv and "
              "tensorboard are optional)");
    spec.logging = chosen;
  });
  YAML::Node env = root["env"];
  if (env && !env.IsNull()) spec.env = v.component(env, PluginKind::Env, "env");

  std::vector<std::string> stage_names;
  YAML::Node stages = root["stages"];
  if (!stages || !stages.IsSequence() || stages.size() == 0) {
    v.error(stages ? stages : root, "stages", "expected a non-empty list of stage names, the order to run them in");
  } else {
    for (std::size_t i = 0; i < stages.size(); ++i) {
      const YAML::Node s = stages[i];
      std::string kp = "stages[" + std::to_string(i) + "]";
      if (!s.IsScalar()) {
        v.error(s, kp, "expected a stage name, got " + Validator::shown(s));
        continue;
      }
      const std::string& name = s.Scalar();
      if (!is_plain_name(name))
        v.error(s, kp,
                "expected a stage name of 1-100 of A-Z a-z 0-9 _ . - (it names the stage's directory), got " +
                    Validator::shown(s));
      else if (std::find(kTopLevel.begin(), kTopLevel.end(), name) != kTopLevel.end())
        v.error(s, kp, "'" + name + "' is a reserved key and cannot name a stage");
      else if (std::find(stage_names.begin(), stage_names.end(), name) != stage_names.end())
        v.error(s, kp, "stage '" + name + "' is listed twice");
      else if (!root[name])
        v.error(s, kp, "stage '" + name + "' has no section; add '" + name + ": {plugin: ...}'");
      else
        stage_names.push_back(name);
    }
  }
  v.all_stages = stage_names;
  for (auto it = root.begin(); it != root.end(); ++it) {
    if (!it->first.IsScalar()) {
      v.error(it->first, "", "a top-level key must be a plain name, got " + Validator::shown(it->first));
      continue;
    }
    std::string key = it->first.Scalar();
    if (std::find(kTopLevel.begin(), kTopLevel.end(), key) != kTopLevel.end()) continue;
    if (std::find(stage_names.begin(), stage_names.end(), key) != stage_names.end()) continue;
    std::vector<std::string> cands = kTopLevel;
    cands.insert(cands.end(), stage_names.begin(), stage_names.end());
    std::string near = closest_match(key, cands);
    v.error(it->first, key,
            "unknown key: not a top-level setting and not a stage listed in 'stages'" +
                (near.empty() ? std::string() : " (did you mean '" + near + "'?)"));
  }

  Params top;  // what stages inherit: the experiment's env
  if (spec.env) top.set("env", spec.env, spec.env->loc);
  for (const auto& name : stage_names) {
    auto c = v.component(root[name], PluginKind::Algorithm, name, &top, true);
    if (c) {
      StageSpec st;
      st.name = name;
      if (YAML::Node cn = root[name]["cache"]) {
        auto b = v.to_bool(cn);
        if (!b)
          v.error(cn, name + ".cache", "expected a boolean (true/false), got " + Validator::shown(cn));
        else
          st.cache = *b;
        for (const auto& [k, val] : c->params.values())
          if (auto str = std::get_if<std::string>(&val); st.cache && str && !str->empty() && (*str)[0] == '@')
            v.error(cn, name + ".cache",
                    "a cached stage cannot take artifacts of this run as input ('" + k + ": " + *str + "')");
      }
      st.component = *c;
      st.outputs = registry.get(c->plugin).outputs();
      v.earlier_stages.emplace_back(name, st.outputs);
      spec.stages.push_back(std::move(st));
    } else {
      v.earlier_stages.emplace_back(name, std::vector<std::string>{});
      v.invalid_stages.push_back(name);
    }
  }
  if (YAML::Node cn = root["compare"]) {
    // The roles of a comparison (e.g. {expert: eval_expert, bc: eval_bc}): stages of this spec.
    if (!cn.IsMap()) v.error(cn, "compare", "expected a map {role: stage, ...}, got " + Validator::shown(cn));
    for (auto it = cn.begin(); cn.IsMap() && it != cn.end(); ++it) {
      const std::string kp = "compare" + (it->first.IsScalar() ? "." + it->first.Scalar() : "");
      if (!it->first.IsScalar() || !is_plain_name(it->first.Scalar())) {
        v.error(it->first, "compare", "a role must be a plain name, got " + Validator::shown(it->first));
      } else if (!it->second.IsScalar()) {
        v.error(it->second, kp, "expected the name of a stage, got " + Validator::shown(it->second));
      } else if (std::find(stage_names.begin(), stage_names.end(), it->second.Scalar()) == stage_names.end()) {
        std::string near = closest_match(it->second.Scalar(), stage_names);
        v.error(it->second, kp,
                "names no stage listed in 'stages'" + (near.empty() ? "" : " (did you mean '" + near + "'?)"));
      } else if (auto dup = std::find_if(spec.compare.begin(), spec.compare.end(),
                                         [&](const auto& rs) { return rs.second == it->second.Scalar(); });
                 dup != spec.compare.end()) {
        v.error(it->second, kp, "stage '" + it->second.Scalar() + "' already has the role '" + dup->first + "'");
      } else {
        spec.compare.emplace_back(it->first.Scalar(), it->second.Scalar());
      }
    }
  }
  if (YAML::Node rn = root["report_sections"]) {
    // Report plugins: [{plugin: NAME, params...}, ...], each plugin once.
    if (!rn.IsSequence())
      v.error(rn, "report_sections",
              "expected a list of report plugins [{plugin: NAME}, ...], got " + Validator::shown(rn));
    for (std::size_t i = 0; rn.IsSequence() && i < rn.size(); ++i) {
      const std::string kp = "report_sections[" + std::to_string(i) + "]";
      auto c = v.component(rn[i], PluginKind::Report, kp);
      if (!c) continue;
      if (std::any_of(spec.report_sections.begin(), spec.report_sections.end(),
                      [&](const ComponentSpec& o) { return o.plugin == c->plugin; }))
        v.error(rn[i], kp, "report plugin '" + c->plugin + "' is listed twice");
      else
        spec.report_sections.push_back(*c);
    }
  }
  if (!v.errors.empty()) throw SpecErrors(std::move(v.errors));

  YAML::Emitter out;
  out << YAML::BeginMap;
  out << YAML::Key << "experiment" << YAML::Value << spec.experiment;
  if (!spec.description.empty()) out << YAML::Key << "description" << YAML::Value << spec.description;
  out << YAML::Key << "seed" << YAML::Value << spec.seed;
  out << YAML::Key << "threads" << YAML::Value << spec.threads;
  out << YAML::Key << "results_dir" << YAML::Value << spec.results_dir;
  // Written only when not the default, so the spec.yaml of a run made before `logging` existed
  // still resolves to the same text (resume compares them).
  if (spec.logging != detail::log_sink_names())
    out << YAML::Key << "logging" << YAML::Value << YAML::Flow << spec.logging;
  if (spec.env) {
    out << YAML::Key << "env" << YAML::Value;
    detail::emit_component(out, *spec.env);
  }
  out << YAML::Key << "stages" << YAML::Value << YAML::Flow << YAML::BeginSeq;
  for (const auto& s : spec.stages) out << s.name;
  out << YAML::EndSeq;
  if (!spec.compare.empty()) {  // only when given: older runs' spec.yaml resolve to the same text
    out << YAML::Key << "compare" << YAML::Value << YAML::Flow << YAML::BeginMap;
    for (const auto& [role, stage] : spec.compare) out << YAML::Key << role << YAML::Value << stage;
    out << YAML::EndMap;
  }
  if (!spec.report_sections.empty()) {  // only when given, like compare
    out << YAML::Key << "report_sections" << YAML::Value << YAML::BeginSeq;
    for (const auto& c : spec.report_sections) detail::emit_component(out, c);
    out << YAML::EndSeq;
  }
  for (const auto& s : spec.stages) {
    out << YAML::Key << s.name << YAML::Value;
    detail::emit_component(out, s.component, s.cache);
  }
  out << YAML::EndMap;
  spec.resolved_yaml = std::string(out.c_str()) + "\n";
  return spec;
}

ComponentSpec component_from_yaml(const std::string& yaml, PluginKind kind, const std::string& file_label,
                                  PluginRegistry& registry) {
  YAML::Node n = detail::parse_yaml(yaml, file_label);
  Validator v{file_label, {}, {}, registry, {}, {}, {}, nullptr};
  auto c = v.component(n, kind, "");
  if (!v.errors.empty() || !c) throw SpecErrors(std::move(v.errors));
  return *c;
}

}  // namespace il
