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

}  // namespace il
