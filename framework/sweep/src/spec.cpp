// Sweep specs: the YAML grammar, the command-line (Hydra multirun) grammar and the expansion of
// dimensions and seeds into trials.
#include "il/sweep/spec.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <set>

#include "il/error.h"
#include "il/files.h"
#include "il/spec.h"
#include "util.h"

namespace il {

using nlohmann::json;
using namespace sweep_detail;

namespace {

// YAML node -> override value text (the same text a user would type after `key=`).
std::string node_text(const YAML::Node& n) {
  if (n.IsScalar()) {
    if (n.Tag() == "!") {  // quoted in the file: keep it a string
      YAML::Emitter e;
      e << YAML::DoubleQuoted << n.Scalar();
      return e.c_str();
    }
    return n.Scalar();
  }
  if (n.IsNull()) return "null";
  YAML::Emitter e;
  e << YAML::Flow << n;
  return e.c_str();
}

// Deterministic draws (std::uniform_*_distribution is implementation-defined).
double unit(std::mt19937_64& g) { return static_cast<double>(g() >> 11) * 0x1.0p-53; }
std::size_t pick(std::mt19937_64& g, std::size_t n) {
  return static_cast<std::size_t>(unit(g) * static_cast<double>(n)) % n;
}

std::string draw(const SweepDimension& d, std::mt19937_64& g) {
  if (!d.continuous()) return d.values[pick(g, d.values.size())];
  double u = unit(g);
  double x = d.log ? std::exp(std::log(d.lo) + u * (std::log(d.hi) - std::log(d.lo))) : d.lo + u * (d.hi - d.lo);
  if (d.integer) {
    if (!d.log) x = d.lo + std::floor(u * (d.hi - d.lo + 1));
    x = std::min(std::max(std::round(x), d.lo), d.hi);
    return std::to_string(static_cast<int64_t>(x));
  }
  return fmt_double(x);
}

std::mt19937_64 dim_rng(uint64_t random_seed, const std::string& key, const char* purpose) {
  return std::mt19937_64(fnv1a(key + "/" + purpose, fnv1a(std::to_string(random_seed))));
}

// Range dimension from lo/hi and one of num/step/samples (or none: continuous).
SweepDimension range_dim(const std::string& key, const std::string& lo_s, const std::string& hi_s, bool log,
                         const std::string& how, double amount, uint64_t random_seed, bool step_excludes_stop,
                         const std::string& where) {
  SweepDimension d;
  d.key = key;
  int64_t li, hi_i;
  d.integer = parse_int(lo_s, li) && parse_int(hi_s, hi_i);
  if (!parse_num(lo_s, d.lo) || !parse_num(hi_s, d.hi))
    throw Error(where + ": " + key + ": range bounds must be numbers (got '" + lo_s + "', '" + hi_s + "')");
  if (!(d.lo <= d.hi)) throw Error(where + ": " + key + ": empty range [" + lo_s + ", " + hi_s + "]");
  if (log && d.lo <= 0) throw Error(where + ": " + key + ": a log range needs positive bounds");
  d.log = log;
  auto add = [&](double x) {
    if (d.integer) {
      std::string s = std::to_string(static_cast<int64_t>(std::llround(x)));
      if (d.values.empty() || d.values.back() != s) d.values.push_back(s);
    } else {
      d.values.push_back(fmt_double(x));
    }
  };
  if (how == "num") {
    int n = static_cast<int>(amount);
    if (n < 1 || amount != n) throw Error(where + ": " + key + ": num must be a positive integer");
    for (int i = 0; i < n; ++i) {
      double t = n == 1 ? 0.0 : static_cast<double>(i) / (n - 1);
      add(log ? std::exp(std::log(d.lo) + t * (std::log(d.hi) - std::log(d.lo))) : d.lo + t * (d.hi - d.lo));
    }
  } else if (how == "step") {
    if (!(amount > 0)) throw Error(where + ": " + key + ": step must be positive");
    int64_t steps = static_cast<int64_t>(std::floor((d.hi - d.lo) / amount + 1e-9));
    if (steps > 100000) throw Error(where + ": " + key + ": too many range values");
    for (int64_t i = 0; i <= steps; ++i) {
      double x = d.lo + static_cast<double>(i) * amount;
      if (step_excludes_stop && x >= d.hi - 1e-12 * std::max(1.0, std::fabs(d.hi))) break;
      add(x);
    }
    if (d.integer) {  // a fractional step on integers keeps them integers only when it is whole
      double ip;
      if (std::modf(amount, &ip) != 0) {
        d.integer = false;
        d.values.clear();
        for (int64_t i = 0; i <= steps; ++i) {
          double x = d.lo + static_cast<double>(i) * amount;
          if (step_excludes_stop && x >= d.hi) break;
          d.values.push_back(fmt_double(x));
        }
      }
    }
    if (d.values.empty()) throw Error(where + ": " + key + ": the range has no values");
  } else if (how == "samples") {
    int n = static_cast<int>(amount);
    if (n < 1 || amount != n) throw Error(where + ": " + key + ": samples must be a positive integer");
    auto g = dim_rng(random_seed, key, "samples");
    SweepDimension cont = d;
    for (int i = 0; i < n; ++i) d.values.push_back(draw(cont, g));
  }
  return d;
}

// `key: value` of the sweep: section -> a dimension (or a fixed override when scalar).
bool yaml_dimension(const std::string& key, const YAML::Node& n, uint64_t random_seed, const std::string& where,
                    SweepDimension& out) {
  auto bad = [&](const std::string& msg) {
    return Error(where + ":" + std::to_string(n.Mark().line + 1) + ": sweep." + key + ": " + msg);
  };
  if (n.IsSequence()) {
    out.key = key;
    for (const auto& e : n) out.values.push_back(node_text(e));
    if (out.values.empty()) throw bad("an empty list of values");
    return true;
  }
  if (!n.IsMap()) return false;
  std::set<std::string> known = {"values",  "choice", "range", "uniform", "loguniform",
                                 "randint", "num",    "step",  "samples", "log"};
  for (const auto& kv : n) {
    auto k = kv.first.as<std::string>();
    if (!known.count(k))
      throw bad("unknown key '" + k +
                "' (expected values, choice, range, uniform, loguniform, randint with num, step, samples, log)");
  }
  for (const char* k : {"values", "choice"}) {
    if (n[k]) {
      if (!n[k].IsSequence()) throw bad(std::string(k) + " must be a list");
      return yaml_dimension(key, n[k], random_seed, where, out);
    }
  }
  YAML::Node r;
  bool log = n["log"] && n["log"].as<bool>();
  for (const char* k : {"range", "uniform", "loguniform", "randint"}) {
    if (n[k]) {
      r = n[k];
      if (std::string(k) == "loguniform") log = true;
    }
  }
  if (!r) throw bad("expected a list, {values: [...]} or {range: [lo, hi], num|step|samples: N}");
  if (!r.IsSequence() || r.size() != 2) throw bad("a range is [lo, hi]");
  std::string how;
  double amount = 0;
  for (const char* k : {"num", "step", "samples"}) {
    if (n[k]) {
      if (!how.empty()) throw bad("give only one of num, step, samples");
      how = k;
      try {
        amount = n[k].as<double>();
      } catch (const YAML::Exception&) {
        throw bad(std::string(k) + " must be a number");
      }
    }
  }
  try {
    out = range_dim(key, r[0].Scalar(), r[1].Scalar(), log, how, amount, random_seed, false, where);
  } catch (const Error& e) {
    throw bad(e.what());
  }
  return true;
}

// Command-line value -> dimension; false when it is a plain (fixed) value.
bool cli_dimension(const std::string& key, const std::string& value, uint64_t random_seed, SweepDimension& out) {
  std::string where = "command line '" + key + "=" + value + "'";
  auto fn = [&](const std::string& name, std::vector<std::string>& args) {
    if (value.rfind(name + "(", 0) != 0 || value.back() != ')') return false;
    args = split_sweep_values(value.substr(name.size() + 1, value.size() - name.size() - 2));
    for (auto& a : args) a = trim(a);
    return true;
  };
  std::vector<std::string> a;
  if (fn("choice", a)) {
    out.key = key;
    out.values = a;
    return true;
  }
  if (fn("range", a)) {
    if (a.size() < 2 || a.size() > 3) throw Error(where + ": range(start, stop[, step])");
    out = range_dim(key, a[0], a[1], false, "step", a.size() == 3 ? std::stod(a[2]) : 1.0, random_seed, true, where);
    return true;
  }
  for (const char* f : {"uniform", "loguniform", "randint"}) {
    if (fn(f, a)) {
      if (a.size() != 2) throw Error(where + ": " + f + "(lo, hi)");
      out = range_dim(key, a[0], a[1], std::string(f) == "loguniform", "", 0, random_seed, false, where);
      if (std::string(f) == "randint" && !out.integer) throw Error(where + ": randint needs integer bounds");
      return true;
    }
  }
  auto parts = split_sweep_values(value);
  if (parts.size() < 2) return false;
  out.key = key;
  out.values = parts;
  return true;
}

std::vector<int64_t> seeds_from_values(const std::vector<std::string>& vals, const std::string& where) {
  std::vector<int64_t> seeds;
  for (const auto& v : vals) {
    std::string t = trim(v);
    if (t.size() >= 2 && t.front() == '"' && t.back() == '"') t = t.substr(1, t.size() - 2);
    try {
      for (auto s : parse_seeds(t)) seeds.push_back(s);
    } catch (const Error& e) {
      throw Error(where + ": seeds: " + e.what());
    }
  }
  return seeds;
}

}  // namespace

std::vector<std::string> split_sweep_values(const std::string& value) {
  std::vector<std::string> out;
  std::string cur;
  int depth = 0;
  char quote = 0;
  for (char c : value) {
    if (quote) {
      if (c == quote) quote = 0;
    } else if (c == '"' || c == '\'') {
      quote = c;
    } else if (c == '[' || c == '{' || c == '(') {
      ++depth;
    } else if (c == ']' || c == '}' || c == ')') {
      --depth;
    } else if (c == ',' && depth == 0) {
      out.push_back(cur);
      cur.clear();
      continue;
    }
    cur += c;
  }
  out.push_back(cur);
  return out;
}

std::vector<std::string> SweepSpec::swept_keys() const {
  std::vector<std::string> k;
  for (const auto& d : dims) k.push_back(d.key);
  if (!seeds.empty()) k.push_back("seed");
  return k;
}

void expand_trials(SweepSpec& spec) {
  spec.trials.clear();
  std::vector<std::vector<std::pair<std::string, std::string>>> settings;
  if (spec.mode == "grid") {
    for (const auto& d : spec.dims)
      if (d.continuous())
        throw Error(spec.file + ": sweep." + d.key +
                    ": a continuous range needs num, step or samples in grid mode (or use mode: random)");
    settings.push_back({});
    for (const auto& d : spec.dims) {
      std::vector<std::vector<std::pair<std::string, std::string>>> next;
      for (const auto& s : settings)
        for (const auto& v : d.values) {
          auto t = s;
          t.emplace_back(d.key, v);
          next.push_back(std::move(t));
        }
      settings = std::move(next);
    }
  } else if (spec.mode == "random") {
    if (spec.samples < 1) throw Error(spec.file + ": mode: random needs samples: N (the number of draws)");
    std::vector<std::mt19937_64> rngs;
    for (const auto& d : spec.dims) rngs.push_back(dim_rng(spec.random_seed, d.key, "draws"));
    for (int64_t i = 0; i < spec.samples; ++i) {
      std::vector<std::pair<std::string, std::string>> s;
      for (std::size_t k = 0; k < spec.dims.size(); ++k) s.emplace_back(spec.dims[k].key, draw(spec.dims[k], rngs[k]));
      settings.push_back(std::move(s));
    }
  } else {
    throw Error(spec.file + ": mode: expected grid or random, got '" + spec.mode + "'");
  }
  int idx = 0;
  for (const auto& s : settings) {
    std::vector<int64_t> seeds = spec.seeds;
    bool with_seed = !seeds.empty();
    if (!with_seed) seeds = {0};
    for (auto seed : seeds) {
      SweepTrial t;
      t.index = idx++;
      for (const auto& [k, v] : s) {
        t.overrides.push_back(k + "=" + v);
        t.params[k] = v;
      }
      if (with_seed) {
        t.overrides.push_back("seed=" + std::to_string(seed));
        t.params["seed"] = std::to_string(seed);
      }
      spec.trials.push_back(std::move(t));
    }
  }
  if (spec.trials.size() > 100000)
    throw Error(spec.file + ": the sweep has " + std::to_string(spec.trials.size()) + " trials (limit 100000)");
}

SweepSpec parse_sweep_spec(const std::string& yaml, const std::string& file_label, const fs::path& base_dir,
                           const std::vector<std::string>& args) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml);
  } catch (const YAML::Exception& e) {
    throw Error(file_label + ":" + std::to_string(e.mark.line + 1) + ": malformed YAML: " + e.msg);
  }
  SweepSpec spec;
  spec.file = file_label;
  spec.name = fs::path(file_label).stem().string();
  auto where = [&](const YAML::Node& n) { return file_label + ":" + std::to_string(n.Mark().line + 1); };
  auto resolve = [&](const std::string& p) {
    fs::path q = p;
    // Relative: to the current directory, else to the sweep file's folder or the nearest ancestor
    // holding it (experiments/x.yaml can name configs/y.yaml of the repository).
    if (q.is_relative() && !fs::exists(q))
      for (fs::path d = base_dir; !d.empty(); d = d.parent_path()) {
        if (fs::exists(d / q)) {
          q = d / q;
          break;
        }
        if (d == d.parent_path()) break;
      }
    return fs::absolute(q).lexically_normal();
  };
  bool is_sweep = root.IsMap() && root["base"];
  if (!is_sweep) {
    // An experiment spec swept from the command line.
    spec.base = fs::absolute(file_label).lexically_normal();
  } else {
    static const std::set<std::string> known = {"base",     "description", "overrides",   "sweep",     "seeds",
                                                "mode",     "samples",     "random_seed", "objective", "direction",
                                                "parallel", "threads",     "launcher",    "name"};
    for (const auto& kv : root) {
      auto k = kv.first.as<std::string>();
      if (!known.count(k)) {
        std::vector<std::string> cands(known.begin(), known.end());
        std::string m = closest_match(k, cands);
        throw Error(where(kv.first) + ": unknown sweep key '" + k + "'" +
                    (m.empty() ? "" : " (did you mean '" + m + "'?)"));
      }
    }
    auto scalar = [&](const char* k, auto& out) {
      YAML::Node n = root[k];
      if (!n || n.IsNull()) return;
      try {
        out = n.as<std::decay_t<decltype(out)>>();
      } catch (const YAML::Exception&) {
        throw Error(where(n) + ": " + k + ": wrong type");
      }
    };
    std::string base;
    scalar("base", base);
    spec.base = resolve(base);
    scalar("name", spec.name);
    scalar("mode", spec.mode);
    scalar("samples", spec.samples);
    scalar("random_seed", spec.random_seed);
    scalar("objective", spec.objective);
    scalar("direction", spec.direction);
    scalar("parallel", spec.parallel);
    scalar("threads", spec.threads);
    if (YAML::Node o = root["overrides"]) {
      if (!o.IsSequence()) throw Error(where(o) + ": overrides: expected a list of KEY=VALUE strings");
      for (const auto& e : o) spec.fixed.push_back(e.as<std::string>());
    }
    if (YAML::Node l = root["launcher"]) {
      if (l.IsScalar())
        spec.launcher["name"] = l.Scalar();
      else if (l.IsMap()) {
        for (const auto& kv : l) {
          const YAML::Node& v = kv.second;
          std::string k = kv.first.as<std::string>();
          if (v.IsSequence()) {
            json a = json::array();
            for (const auto& e : v) a.push_back(e.as<std::string>());
            spec.launcher[k] = a;
          } else {
            spec.launcher[k] = v.IsNull() ? std::string() : v.as<std::string>();
          }
        }
      } else {
        throw Error(where(l) + ": launcher: expected a name or {name: ..., options}");
      }
    }
    if (YAML::Node s = root["sweep"]) {
      if (!s.IsMap()) throw Error(where(s) + ": sweep: expected a mapping of dotted keys to values");
      for (const auto& kv : s) {
        std::string key = kv.first.as<std::string>();
        SweepDimension d;
        if (yaml_dimension(key, kv.second, spec.random_seed, file_label, d)) {
          if (key == "seed") {
            if (d.continuous()) throw Error(where(kv.second) + ": sweep.seed: seeds must be a list");
            spec.seeds = seeds_from_values(d.values, where(kv.second));
          } else {
            spec.dims.push_back(std::move(d));
          }
        } else {
          spec.fixed.push_back(key + "=" + node_text(kv.second));
        }
      }
    }
    if (YAML::Node s = root["seeds"]) {
      std::vector<std::string> vals;
      if (s.IsSequence())
        for (const auto& e : s) vals.push_back(node_text(e));
      else
        vals.push_back(s.Scalar());
      spec.seeds = seeds_from_values(vals, where(s));
    }
  }
  // Command-line arguments: swept values replace the file's dimension of the same key.
  for (const auto& a : args) {
    if (!a.empty() && a[0] == '~') {
      spec.fixed.push_back(a);
      continue;
    }
    auto eq = a.find('=');
    if (eq == std::string::npos || eq == 0)
      throw Error("sweep argument '" + a + "': expected KEY=VALUE or KEY=V1,V2,...");
    std::string key = a.substr(0, eq), value = a.substr(eq + 1);
    if (!key.empty() && key[0] == '+') key = key.substr(1);
    auto known = [&](const char* k) { return key == k; };
    // The sweep's own keys (no experiment spec has them at its top level).
    if (known("mode")) {
      spec.mode = value;
      continue;
    }
    if (known("objective")) {
      spec.objective = value;
      continue;
    }
    if (known("direction")) {
      spec.direction = value;
      continue;
    }
    SweepDimension d;
    if (cli_dimension(key, value, spec.random_seed, d)) {
      if (key == "seed") {
        if (d.continuous()) throw Error("command line seed=" + value + ": seeds must be a list or range");
        spec.seeds = seeds_from_values(d.values, "command line");
        continue;
      }
      bool replaced = false;
      for (auto& e : spec.dims)
        if (e.key == key) {
          e = d;
          replaced = true;
        }
      if (!replaced) spec.dims.push_back(std::move(d));
    } else {
      std::erase_if(spec.dims, [&](const SweepDimension& e) { return e.key == key; });
      if (key == "seed") spec.seeds.clear();
      spec.fixed.push_back(a);
    }
  }
  for (const auto& f : spec.fixed) parse_override(f);  // syntax check
  if (spec.direction != "max" && spec.direction != "min") throw Error(file_label + ": direction: expected max or min");
  if (spec.parallel < 0 || spec.threads < 0) throw Error(file_label + ": parallel and threads must be >= 0");
  if (spec.launcher.is_object() && !spec.launcher.contains("name")) spec.launcher["name"] = "local";
  expand_trials(spec);
  return spec;
}

SweepSpec load_sweep_spec(const fs::path& file, const std::vector<std::string>& args) {
  std::string text;
  try {
    text = read_file(file);
  } catch (const std::exception& e) {
    throw Error(file.string() + ": cannot read the sweep spec: " + e.what());
  }
  return parse_sweep_spec(text, file.string(), fs::absolute(file).parent_path(), args);
}

}  // namespace il
