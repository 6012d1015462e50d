// Plugin parameters: the schema a plugin declares (name, type, default, range/choices, doc) and
// the validated values it receives. Validation happens before anything runs (spec.h).
#pragma once
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "il/error.h"

namespace il {

// Report: a report plugin, whose object (il::report::Contributor, framework/report) adds a study's
// sections and figures to a run's report; named in a spec's `report_sections:`.
enum class PluginKind : uint32_t { Env = 1, Policy = 2, Algorithm = 3, Evaluator = 4, Report = 5 };
const char* kind_name(PluginKind k);

enum class ParamType {
  Bool,
  Int,
  Float,
  String,
  IntList,
  FloatList,
  StringList,
  Seeds,      // "A:B" (half-open range) or a list of integers; stored as IntList
  Artifact,   // "@stage/name" (an output of an earlier stage of this run) or a file path
  Component,  // a nested {plugin: NAME, ...params} of a given kind
};
const char* type_name(ParamType t);

struct ComponentSpec;

using Value = std::variant<std::monostate, bool, int64_t, double, std::string, std::vector<int64_t>,
                           std::vector<double>, std::vector<std::string>, std::shared_ptr<ComponentSpec>>;

struct ParamDef {
  std::string name;
  ParamType type = ParamType::Float;
  std::string doc;
  Value default_value;  // monostate: required
  bool required = false;
  std::optional<double> min, max;  // inclusive range for numbers (and list elements)
  std::vector<std::string> choices;
  PluginKind component_kind = PluginKind::Env;  // for Component
  bool optional_value = false;                  // may stay unset (no default, not required)
  std::string unless_given;                     // no default when this parameter is given (see Ref)
  std::string expected() const;                 // "an integer in [1, 1000]", for messages
};

// Declared by each plugin. Builder style:
//   s.add_int("epochs", 20, "passes over the dataset").range(1, 10000);
class Schema {
 public:
  class Ref {
   public:
    Ref(ParamDef& d) : d_(d) {}
    Ref& range(double lo, double hi) {
      d_.min = lo;
      d_.max = hi;
      return *this;
    }
    Ref& min(double lo) {
      d_.min = lo;
      return *this;
    }
    Ref& max(double hi) {
      d_.max = hi;
      return *this;
    }
    Ref& choices(std::vector<std::string> c) {
      d_.choices = std::move(c);
      return *this;
    }
    Ref& required();
    // For Component parameters: the plugin used (with its defaults) when the key is absent.
    Ref& default_plugin(const std::string& name);
    Ref& optional();
    // No default when parameter `other` is given: e.g. a learner's `policy` (default cnn) when a
    // saved `checkpoint` replaces it, so a checkpoint of another plugin is not checked against a
    // default the user never wrote. Giving both is an error.
    Ref& unless_given(const std::string& other) {
      d_.unless_given = other;
      return *this;
    }

   private:
    ParamDef& d_;
  };

  Ref add_bool(const std::string& name, bool def, const std::string& doc);
  Ref add_int(const std::string& name, int64_t def, const std::string& doc);
  Ref add_float(const std::string& name, double def, const std::string& doc);
  Ref add_string(const std::string& name, const std::string& def, const std::string& doc);
  Ref add_int_list(const std::string& name, std::vector<int64_t> def, const std::string& doc);
  Ref add_float_list(const std::string& name, std::vector<double> def, const std::string& doc);
  Ref add_string_list(const std::string& name, std::vector<std::string> def, const std::string& doc);
  Ref add_seeds(const std::string& name, const std::string& def, const std::string& doc);
  Ref add_artifact(const std::string& name, const std::string& doc);                    // required unless .optional()
  Ref add_component(const std::string& name, PluginKind kind, const std::string& doc);  // required unless .optional()

  const std::vector<ParamDef>& params() const { return defs_; }
  const ParamDef* find(const std::string& name) const;
  std::vector<std::string> names() const;

 private:
  Ref add(ParamDef d);
  std::vector<ParamDef> defs_;
};

// Validated parameter values with defaults filled in. Getters throw il::Error naming the key if
// the plugin asks for a type its schema did not declare (a plugin bug, not a user error).
class Params {
 public:
  bool has(const std::string& key) const;
  bool get_bool(const std::string& key) const;
  int64_t get_int(const std::string& key) const;
  double get_float(const std::string& key) const;  // also accepts an Int value
  const std::string& get_string(const std::string& key) const;
  std::vector<int64_t> get_int_list(const std::string& key) const;
  std::vector<double> get_float_list(const std::string& key) const;
  std::vector<std::string> get_string_list(const std::string& key) const;
  const ComponentSpec& get_component(const std::string& key) const;
  std::vector<int64_t> get_seeds(const std::string& key) const;  // "A:B" or a list
  const Value& get(const std::string& key) const;

  void set(const std::string& key, Value v, SourceLoc loc = {});
  const SourceLoc& loc(const std::string& key) const;
  const std::map<std::string, Value>& values() const { return values_; }

 private:
  std::map<std::string, Value> values_;
  std::map<std::string, SourceLoc> locs_;
};

// One declaration per hyperparameter (CleanRL's rule: name, default and doc in one place). A
// plugin keeps its options in a struct whose member initialisers are the defaults and lists each
// once in `fields`; the schema is declared from that list and the values are read back through it,
// so a name is never spelled twice:
//
//   struct BcArgs {
//     int64_t epochs = 20;
//     double learning_rate = 3e-4;
//     template <class F> void fields(F& f) {
//       f("epochs", epochs, "Passes over the training split").range(0, 100000);
//       f("learning_rate", learning_rate, "Adam learning rate").range(0, 10);
//     }
//   };
//   void describe(il::Schema& s) { il::declare_fields<BcArgs>(s); /* then artifacts, components */ }
//   const auto a = il::read_fields<BcArgs>(ctx.params());  // a.epochs, a.learning_rate
//
// Members may be bool, int64_t, double, std::string or a vector of int64_t, double or std::string.
// Artifacts, components and seeds stay declared with Schema::add_* (they are inputs, not options).
namespace detail {
struct FieldDeclarer {
  Schema& s;
  Schema::Ref operator()(const std::string& n, bool& v, const std::string& doc) { return s.add_bool(n, v, doc); }
  Schema::Ref operator()(const std::string& n, int64_t& v, const std::string& doc) { return s.add_int(n, v, doc); }
  Schema::Ref operator()(const std::string& n, double& v, const std::string& doc) { return s.add_float(n, v, doc); }
  Schema::Ref operator()(const std::string& n, std::string& v, const std::string& doc) {
    return s.add_string(n, v, doc);
  }
  Schema::Ref operator()(const std::string& n, std::vector<int64_t>& v, const std::string& doc) {
    return s.add_int_list(n, v, doc);
  }
  Schema::Ref operator()(const std::string& n, std::vector<double>& v, const std::string& doc) {
    return s.add_float_list(n, v, doc);
  }
  Schema::Ref operator()(const std::string& n, std::vector<std::string>& v, const std::string& doc) {
    return s.add_string_list(n, v, doc);
  }
};
struct FieldReader {
  const Params& p;
  ParamDef ignored;  // what .range() / .choices() set while reading (validation has applied them)
  template <class V>
  Schema::Ref set(V& v, V x) {
    v = std::move(x);
    return ignored;
  }
  Schema::Ref operator()(const std::string& n, bool& v, const std::string&) { return set(v, p.get_bool(n)); }
  Schema::Ref operator()(const std::string& n, int64_t& v, const std::string&) { return set(v, p.get_int(n)); }
  Schema::Ref operator()(const std::string& n, double& v, const std::string&) { return set(v, p.get_float(n)); }
  Schema::Ref operator()(const std::string& n, std::string& v, const std::string&) { return set(v, p.get_string(n)); }
  Schema::Ref operator()(const std::string& n, std::vector<int64_t>& v, const std::string&) {
    return set(v, p.get_int_list(n));
  }
  Schema::Ref operator()(const std::string& n, std::vector<double>& v, const std::string&) {
    return set(v, p.get_float_list(n));
  }
  Schema::Ref operator()(const std::string& n, std::vector<std::string>& v, const std::string&) {
    return set(v, p.get_string_list(n));
  }
};
}  // namespace detail

template <class T>
void declare_fields(Schema& s) {
  T defaults;
  detail::FieldDeclarer d{s};
  defaults.fields(d);
}
template <class T>
T read_fields(const Params& p) {
  T t;
  detail::FieldReader r{p, {}};
  t.fields(r);
  return t;
}

// For a plugin's validate(): exactly one of two optional parameters is set (e.g. a stage's policy
// as a plugin `policy` or as a saved `checkpoint`); throws il::Error saying which and why.
void require_one_of(const Params& p, const std::string& a, const std::string& b);

// A plugin instance in a spec: which plugin, its validated parameters, and where it was written.
struct ComponentSpec {
  std::string plugin;
  PluginKind kind = PluginKind::Env;
  Params params;
  std::string key_path;  // e.g. "bc.policy"
  SourceLoc loc;
};

// A component as YAML text, defaults filled in (checkpoints and datasets record how to recreate
// the object this way; the host parses it back against the plugin's schema, PluginFactory).
std::string component_to_yaml(const ComponentSpec& c);

// A seeds parameter's text: "A:B" is the half-open range [A, B), "A" the one seed A; throws
// il::Error for anything else.
std::vector<int64_t> parse_seeds(const std::string& text);

}  // namespace il
