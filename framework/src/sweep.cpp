// Sweeps: spec parsing, trial expansion, the manifest, trial execution and the launchers.
#include "il/sweep.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <iostream>
#include <mutex>
#include <optional>
#include <random>
#include <set>
#include <sstream>
#include <thread>

#include "il/error.h"
#include "il/files.h"
#include "il/registry.h"
#include "il/spec.h"
#include "il/threadpool.h"
#include "provenance.h"

namespace il {

using nlohmann::json;

namespace {

std::string fmt_double(double d) {
  char buf[64];
  auto r = std::to_chars(buf, buf + sizeof buf, d);
  std::string s(buf, r.ptr);
  if (s.find_first_of(".eEn") == std::string::npos) s += ".0";
  return s;
}

bool parse_int(const std::string& s, int64_t& out) {
  if (s.empty()) return false;
  auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), out);
  return ec == std::errc() && p == s.data() + s.size();
}

bool parse_num(const std::string& s, double& out) {
  if (s.empty()) return false;
  char* end = nullptr;
  out = std::strtod(s.c_str(), &end);
  return end == s.c_str() + s.size();
}

std::string trim(const std::string& s) {
  auto a = s.find_first_not_of(" \t");
  if (a == std::string::npos) return "";
  auto b = s.find_last_not_of(" \t");
  return s.substr(a, b - a + 1);
}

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

uint64_t fnv1a(const std::string& s, uint64_t h = 1469598103934665603ULL) {
  for (unsigned char c : s) {
    h ^= c;
    h *= 1099511628211ULL;
  }
  return h;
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

std::string shell_quote(const std::string& s) {
  if (!s.empty() && s.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_-.,/:=+@%") ==
                        std::string::npos)
    return s;
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

// Interruption of the local launcher.
volatile sig_atomic_t g_sweep_stop = 0;
void on_stop(int) { g_sweep_stop = 1; }

std::map<std::string, LauncherFactory>& launcher_table();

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
    if (known("mode")) {
      spec.mode = value;
      continue;
    }
    if (known("samples") && !is_sweep) { /* an experiment key could be named samples; only a sweep's */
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

// --- the manifest ---------------------------------------------------------------------------------

namespace {

struct FileLock {
  int fd = -1;
  FileLock(const fs::path& p, bool exclusive_nonblocking = false) {
    fd = ::open(p.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd < 0) throw Error(p.string() + ": cannot open the lock file");
    if (exclusive_nonblocking) {
      if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
        ::close(fd);
        fd = -1;
      }
    } else if (::flock(fd, LOCK_EX) != 0) {
      ::close(fd);
      throw Error(p.string() + ": cannot lock");
    }
  }
  ~FileLock() {
    if (fd >= 0) ::close(fd);
  }
  bool held() const { return fd >= 0; }
};

json* find_trial(json& m, int index) {
  for (auto& t : m["trials"])
    if (t.value("index", -1) == index) return &t;
  return nullptr;
}

}  // namespace

json read_manifest(const fs::path& sweep_dir) {
  fs::path p = sweep_dir / "sweep.json";
  if (!entry_exists(p)) throw Error(sweep_dir.string() + ": not a sweep directory (no sweep.json)");
  try {
    return json::parse(read_file(p));
  } catch (const json::exception& e) {
    throw Error(p.string() + ": corrupt manifest: " + e.what());
  }
}

void update_manifest(const fs::path& sweep_dir, const std::function<void(json&)>& fn) {
  FileLock lock(sweep_dir / ".manifest.lock");
  json m = fs::exists(sweep_dir / "sweep.json") ? read_manifest(sweep_dir) : json::object();
  fn(m);
  m["updated"] = detail::utc_now();
  write_file_atomic(sweep_dir / "sweep.json", m.dump(2) + "\n");
}

bool trial_run_complete(const fs::path& run_dir) {
  if (!fs::is_regular_file(run_dir / "state.json") || !fs::is_regular_file(run_dir / "spec.yaml")) return false;
  try {
    json state = json::parse(read_file(run_dir / "state.json"));
    YAML::Node spec = YAML::LoadFile((run_dir / "spec.yaml").string());
    YAML::Node stages = spec["stages"];
    if (!stages || !stages.IsSequence() || stages.size() == 0) return false;
    for (const auto& s : stages) {
      auto name = s.as<std::string>();
      if (!state["stages"].contains(name) || state["stages"][name].value("status", "") != "done") return false;
    }
    return true;
  } catch (...) {
    return false;
  }
}

json objective_value(const json& summary, const std::string& path) {
  const json* cur = &summary;
  std::stringstream ss(path);
  std::string part;
  while (std::getline(ss, part, '.')) {
    if (!cur->is_object() || !cur->contains(part)) return nullptr;
    cur = &(*cur)[part];
  }
  return *cur;
}

// --- preparing a sweep ----------------------------------------------------------------------------

std::vector<std::string> Sweep::trial_command(const SweepTrial& t, const SweepOptions& opt) const {
  fs::path run_dir = dir / ("trial_" + std::to_string(t.index));
  std::vector<std::string> argv = {opt.runner.string()};
  // A retried trial starts afresh (begin_trial moves an earlier attempt to .attempts/).
  argv.push_back("run");
  argv.push_back(spec.base.string());
  for (const auto& f : spec.fixed) argv.push_back(f);
  if (pass_threads) argv.push_back("threads=" + std::to_string(trial_threads));
  for (const auto& o : t.overrides) argv.push_back(o);
  argv.push_back("--run-dir");
  argv.push_back(run_dir.string());
  for (const auto& p : opt.plugin_dirs) {
    argv.push_back("--plugin-path");
    argv.push_back(fs::absolute(p).string());
  }
  return argv;
}

namespace {

json spec_to_json(const SweepSpec& s) {
  json dims = json::array();
  for (const auto& d : s.dims) {
    json j = {{"key", d.key}};
    if (d.continuous())
      j.update({{"lo", d.lo}, {"hi", d.hi}, {"log", d.log}, {"integer", d.integer}});
    else
      j["values"] = d.values;
    dims.push_back(j);
  }
  json trials = json::array();
  for (const auto& t : s.trials)
    trials.push_back({{"index", t.index}, {"overrides", t.overrides}, {"params", t.params}});
  return {{"file", s.file},
          {"base", s.base.string()},
          {"name", s.name},
          {"fixed_overrides", s.fixed},
          {"dims", dims},
          {"seeds", s.seeds},
          {"mode", s.mode},
          {"samples", s.samples},
          {"random_seed", s.random_seed},
          {"objective", s.objective},
          {"direction", s.direction},
          {"parallel", s.parallel},
          {"threads", s.threads},
          {"launcher", s.launcher},
          {"swept", s.swept_keys()}};
}

SweepSpec spec_from_manifest(const json& m) {
  SweepSpec s;
  const json& j = m.at("spec");
  s.file = j.value("file", "");
  s.base = j.value("base", "");
  s.name = j.value("name", "");
  s.fixed = j.value("fixed_overrides", std::vector<std::string>{});
  for (const auto& d : j.value("dims", json::array())) {
    SweepDimension e;
    e.key = d.at("key");
    if (d.contains("values"))
      e.values = d["values"].get<std::vector<std::string>>();
    else {
      e.lo = d.value("lo", 0.0);
      e.hi = d.value("hi", 0.0);
      e.log = d.value("log", false);
      e.integer = d.value("integer", false);
    }
    s.dims.push_back(e);
  }
  s.seeds = j.value("seeds", std::vector<int64_t>{});
  s.mode = j.value("mode", "grid");
  s.samples = j.value("samples", int64_t{0});
  s.random_seed = j.value("random_seed", uint64_t{0});
  s.objective = j.value("objective", s.objective);
  s.direction = j.value("direction", s.direction);
  s.parallel = j.value("parallel", 0);
  s.threads = j.value("threads", 0);
  s.launcher = j.value("launcher", json::object());
  for (const auto& t : m.at("trials")) {
    SweepTrial tr;
    tr.index = t.at("index");
    tr.overrides = t.at("overrides").get<std::vector<std::string>>();
    tr.params = t.value("params", std::map<std::string, std::string>{});
    s.trials.push_back(tr);
  }
  return s;
}

}  // namespace

Sweep prepare_sweep(const SweepSpec& spec, PluginRegistry& registry, const SweepOptions& opt) {
  Sweep sw;
  sw.spec = spec;
  ExperimentSpec base = load_spec(spec.base, spec.fixed, registry);  // an invalid base stops the sweep
  sw.pass_threads = base.threads == 0;
  sw.trial_threads = base.threads > 0 ? static_cast<int>(base.threads) : (spec.threads > 0 ? spec.threads : 1);

  // Validate every trial; remember the problems (an invalid trial is failed, never launched).
  std::map<int, std::string> invalid;
  std::string hash_text = read_file(spec.base) + "\n";
  for (const auto& inc : base.includes) hash_text += read_file(inc) + "\n";  // an edited include is another sweep
  for (const auto& f : spec.fixed) hash_text += f + "\n";
  for (const auto& t : spec.trials) {
    std::vector<std::string> ov = spec.fixed;
    if (sw.pass_threads) ov.push_back("threads=" + std::to_string(sw.trial_threads));
    ov.insert(ov.end(), t.overrides.begin(), t.overrides.end());
    try {
      load_spec(spec.base, ov, registry);
    } catch (const std::exception& e) {
      invalid[t.index] = std::string("invalid trial spec: ") + e.what();
    }
    for (const auto& o : t.overrides) hash_text += o + " ";
    hash_text += "\n";
  }
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(fnv1a(hash_text)));
  sw.id = spec.name + "-" + std::string(hex).substr(0, 8);
  sw.dir = opt.sweep_dir.empty() ? fs::path(base.results_dir) / base.experiment / ("sweep-" + sw.id) : opt.sweep_dir;
  sw.dir = fs::absolute(sw.dir).lexically_normal();
  if (opt.dry_run) return sw;  // a dry run writes nothing
  fs::create_directories(sw.dir);

  update_manifest(sw.dir, [&](json& m) {
    if (m.contains("id") && m["id"] != sw.id && m.contains("trials") && !m["trials"].empty()) {
      // An explicitly named directory that holds another sweep: refuse rather than mix trials.
      bool same = m["trials"].size() == spec.trials.size();
      for (std::size_t i = 0; same && i < spec.trials.size(); ++i)
        same = m["trials"][i].value("overrides", std::vector<std::string>{}) == spec.trials[i].overrides;
      if (!same)
        throw Error(sw.dir.string() + ": holds a different sweep (" + m["id"].get<std::string>() +
                    "); use another --sweep-dir");
    }
    json old = m.contains("trials") ? m["trials"] : json::array();
    m["format"] = 1;
    m["id"] = sw.id;
    if (!m.contains("created")) m["created"] = detail::utc_now();
    m["experiment"] = base.experiment;
    m["objective"] = spec.objective;
    m["direction"] = spec.direction;
    m["swept"] = spec.swept_keys();
    m["trial_threads"] = sw.trial_threads;
    m["pass_threads"] = sw.pass_threads;
    m["spec"] = spec_to_json(spec);
    json trials = json::array();
    for (const auto& t : spec.trials) {
      json rec = {{"index", t.index},     {"overrides", t.overrides},
                  {"params", t.params},   {"run_dir", "trial_" + std::to_string(t.index)},
                  {"status", "pending"},  {"error", nullptr},
                  {"objective", nullptr}, {"attempts", 0}};
      for (const auto& o : old)
        if (o.value("index", -1) == t.index && o.value("overrides", std::vector<std::string>{}) == t.overrides) {
          for (auto it = o.begin(); it != o.end(); ++it) rec[it.key()] = it.value();
        }
      if (invalid.count(t.index)) {
        rec["status"] = "invalid";
        rec["error"] = invalid[t.index];
      } else if (rec["status"] == "invalid") {
        rec["status"] = "pending";
        rec["error"] = nullptr;
      }
      trials.push_back(rec);
    }
    m["trials"] = trials;
  });
  return sw;
}

Sweep open_sweep(const fs::path& sweep_dir) {
  json m = read_manifest(sweep_dir);
  Sweep sw;
  sw.spec = spec_from_manifest(m);
  sw.dir = fs::absolute(sweep_dir).lexically_normal();
  sw.id = m.value("id", "");
  sw.trial_threads = m.value("trial_threads", 1);
  sw.pass_threads = m.value("pass_threads", false);
  return sw;
}

// --- running one trial ----------------------------------------------------------------------------

namespace {

std::string last_error_lines(const fs::path& out_file, std::size_t from) {
  std::string text;
  try {
    text = read_file(out_file);
  } catch (...) {
    return "";
  }
  if (from < text.size()) text = text.substr(from);
  std::vector<std::string> lines, errors;
  std::stringstream ss(text);
  std::string l;
  while (std::getline(ss, l)) {
    if (trim(l).empty()) continue;
    lines.push_back(l);
    if (l.rfind("error:", 0) == 0) errors.push_back(l.substr(6));
  }
  std::string r;
  if (!errors.empty())
    r = trim(errors.back());
  else {
    for (std::size_t i = lines.size() > 3 ? lines.size() - 3 : 0; i < lines.size(); ++i)
      r += (r.empty() ? "" : "\n") + lines[i];
  }
  if (r.size() > 2000) r = r.substr(0, 2000) + "...";
  return r;
}

// Starts a trial process with its output appended to run_dir/runner.out; returns the pid.
pid_t spawn_trial(const std::vector<std::string>& argv, const fs::path& out_file) {
  std::vector<char*> cargv;
  for (const auto& a : argv) cargv.push_back(const_cast<char*>(a.c_str()));
  cargv.push_back(nullptr);
  pid_t parent = ::getpid();
  pid_t pid = ::fork();
  if (pid < 0) throw Error("fork failed");
  if (pid == 0) {
    ::prctl(PR_SET_PDEATHSIG, SIGTERM);  // a killed sweep takes its trials with it
    if (::getppid() != parent) ::_exit(127);
    int fd = ::open(out_file.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
    int null = ::open("/dev/null", O_RDONLY);
    if (fd >= 0) {
      ::dup2(fd, 1);
      ::dup2(fd, 2);
    }
    if (null >= 0) ::dup2(null, 0);
    ::signal(SIGINT, SIG_DFL);
    ::signal(SIGTERM, SIG_DFL);
    ::execv(cargv[0], cargv.data());
    std::fprintf(stderr, "error: cannot execute %s\n", cargv[0]);
    ::_exit(127);
  }
  return pid;
}

struct TrialStart {
  fs::path run_dir, out;
  std::size_t out_offset = 0;
  std::chrono::steady_clock::time_point t0;
};

TrialStart begin_trial(const Sweep& sw, const SweepTrial& t, const std::vector<std::string>& argv) {
  TrialStart s;
  s.run_dir = sw.dir / ("trial_" + std::to_string(t.index));
  if (fs::exists(s.run_dir / "state.json")) {
    // An earlier, unfinished attempt: keep it for diagnosis under .attempts/ and start afresh.
    fs::path keep = sw.dir / ".attempts";
    fs::create_directories(keep);
    fs::path dst;
    for (int k = 1; fs::exists(dst = keep / ("trial_" + std::to_string(t.index) + "." + std::to_string(k))); ++k) {}
    fs::rename(s.run_dir, dst);
  }
  fs::create_directories(s.run_dir);
  s.out = s.run_dir / "runner.out";
  std::error_code ec;
  s.out_offset = fs::exists(s.out) ? static_cast<std::size_t>(fs::file_size(s.out, ec)) : 0;
  {
    std::string cmd;
    for (const auto& a : argv) cmd += (cmd.empty() ? "" : " ") + shell_quote(a);
    FILE* f = std::fopen(s.out.c_str(), "a");
    if (f) {
      std::fprintf(f, "=== %s on %s: %s\n", detail::utc_now().c_str(), detail::host_name().c_str(), cmd.c_str());
      std::fclose(f);
    }
    s.out_offset = fs::exists(s.out) ? static_cast<std::size_t>(fs::file_size(s.out, ec)) : 0;
  }
  s.t0 = std::chrono::steady_clock::now();
  auto env = [](const char* k) { return std::string(std::getenv(k) ? std::getenv(k) : ""); };
  std::string job = env("SLURM_ARRAY_JOB_ID").empty() ? env("SLURM_JOB_ID") : env("SLURM_ARRAY_JOB_ID");
  std::string task = env("SLURM_ARRAY_TASK_ID");
  update_manifest(sw.dir, [&](json& m) {
    if (json* r = find_trial(m, t.index)) {
      (*r)["status"] = "running";
      (*r)["error"] = nullptr;
      (*r)["attempts"] = r->value("attempts", 0) + 1;
      (*r)["started"] = detail::utc_now();
      (*r)["host"] = detail::host_name();
      if (!job.empty()) (*r)["slurm_job_id"] = job;
      if (!task.empty()) (*r)["slurm_task_id"] = task;
      r->erase("finished");
    }
  });
  return s;
}

// Records a finished trial process; returns true when the trial is done.
bool finish_trial(const Sweep& sw, const SweepTrial& t, const TrialStart& s, int wait_status, std::string* message,
                  bool interrupted = false) {
  double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - s.t0).count();
  bool exited = WIFEXITED(wait_status);
  int code = exited ? WEXITSTATUS(wait_status) : -1;
  bool done = exited && code == 0 && trial_run_complete(s.run_dir);
  json objective = nullptr;
  json summary;
  if (fs::exists(s.run_dir / "summary.json")) {
    try {
      summary = json::parse(read_file(s.run_dir / "summary.json"));
      objective = objective_value(summary, sw.spec.objective);
    } catch (...) {}
  }
  std::string err;
  if (!done) {
    if (interrupted)
      err = "interrupted (the sweep was stopped); re-run the sweep to resume it";
    else if (WIFSIGNALED(wait_status))
      err = "killed by signal " + std::to_string(WTERMSIG(wait_status));
    std::string lines = err.empty() ? last_error_lines(s.out, s.out_offset) : "";
    if (!lines.empty()) err = lines;
    if (err.empty()) err = "exit status " + std::to_string(code);
  }
  update_manifest(sw.dir, [&](json& m) {
    if (json* r = find_trial(m, t.index)) {
      (*r)["status"] = done ? "done" : "failed";
      (*r)["error"] = done ? json(nullptr) : json(err);
      (*r)["exit_code"] = code;
      (*r)["objective"] = objective.is_number() ? objective : json(nullptr);
      (*r)["finished"] = detail::utc_now();
      (*r)["wall_time_s"] = wall;
    }
  });
  if (message) {
    char b[64];
    std::snprintf(b, sizeof b, "%.1f s", wall);
    *message = done ? std::string("done in ") + b + (objective.is_number() ? ", objective " + objective.dump() : "")
                    : "FAILED after " + std::string(b) + ": " + err;
  }
  return done;
}

}  // namespace

int run_sweep_trial(const Sweep& sw, int index, const SweepOptions& opt) {
  const SweepTrial* t = nullptr;
  for (const auto& e : sw.spec.trials)
    if (e.index == index) t = &e;
  if (!t)
    throw Error(sw.dir.string() + ": no trial " + std::to_string(index) + " (the sweep has " +
                std::to_string(sw.spec.trials.size()) + ")");
  json m = read_manifest(sw.dir);
  json* rec = find_trial(m, index);
  if (rec && rec->value("status", "") == "invalid") {
    std::cerr << "trial " << index << ": " << rec->value("error", "") << "\n";
    return 1;
  }
  fs::path run_dir = sw.dir / ("trial_" + std::to_string(index));
  if (trial_run_complete(run_dir)) {
    update_manifest(sw.dir, [&](json& mm) {
      if (json* r = find_trial(mm, index); r && r->value("status", "") != "done") (*r)["status"] = "done";
    });
    std::cerr << "trial " << index << ": already done\n";
    return 0;
  }
  auto argv = sw.trial_command(*t, opt);
  TrialStart s = begin_trial(sw, *t, argv);
  pid_t pid = spawn_trial(argv, s.out);
  int st = 0;
  while (::waitpid(pid, &st, 0) < 0 && errno == EINTR) {}
  std::string msg;
  bool done = finish_trial(sw, *t, s, st, &msg);
  std::cerr << "trial " << index << " " << msg << "\n";
  return done ? 0 : 1;
}

// --- launchers ------------------------------------------------------------------------------------

namespace {

std::map<std::string, LauncherFactory>& launcher_table() {
  static std::map<std::string, LauncherFactory> t;
  return t;
}
std::mutex g_launcher_mu;

class LocalLauncher : public Launcher {
 public:
  int launch(Sweep& sw, const std::vector<int>& todo, const SweepOptions& opt) override {
    int parallel = opt.parallel > 0 ? opt.parallel : sw.spec.parallel;
    if (parallel <= 0) parallel = std::max(1, hardware_threads() / std::max(1, sw.trial_threads));
    if (opt.dry_run) {
      for (int k : todo) {
        std::string cmd;
        for (const auto& a : sw.trial_command(sw.spec.trials[k], opt)) cmd += (cmd.empty() ? "" : " ") + shell_quote(a);
        std::cout << cmd << "\n";
      }
      return 0;
    }
    if (!opt.quiet)
      std::cerr << "sweep " << sw.dir.string() << ": " << todo.size() << " trial(s) to run, " << parallel
                << " at a time (" << sw.trial_threads << " thread(s) each)\n";
    g_sweep_stop = 0;
    struct sigaction sa {
    }, old_int{}, old_term{};
    sa.sa_handler = on_stop;
    sigemptyset(&sa.sa_mask);
    ::sigaction(SIGINT, &sa, &old_int);
    ::sigaction(SIGTERM, &sa, &old_term);
    std::map<pid_t, std::pair<int, TrialStart>> running;
    std::size_t next = 0, finished = 0;
    int failures = 0;
    bool stopping = false;
    while (next < todo.size() || !running.empty()) {
      if (g_sweep_stop && !stopping) {
        stopping = true;
        std::cerr << "sweep: interrupted; stopping " << running.size() << " running trial(s)\n";
        for (auto& [pid, _] : running) ::kill(pid, SIGTERM);
      }
      while (!stopping && next < todo.size() && static_cast<int>(running.size()) < parallel) {
        const SweepTrial& t = sw.spec.trials[todo[next++]];
        auto argv = sw.trial_command(t, opt);
        TrialStart s = begin_trial(sw, t, argv);
        pid_t pid = spawn_trial(argv, s.out);
        running.emplace(pid, std::make_pair(t.index, s));
      }
      if (stopping && running.empty()) break;
      int st = 0;
      pid_t pid = ::waitpid(-1, &st, WNOHANG);
      if (pid <= 0) {
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
        continue;
      }
      auto it = running.find(pid);
      if (it == running.end()) continue;
      std::string msg;
      bool ok = finish_trial(sw, sw.spec.trials[it->second.first], it->second.second, st, &msg, stopping);
      if (!ok) ++failures;
      ++finished;
      if (!opt.quiet)
        std::cerr << "[" << finished << "/" << todo.size() << "] trial " << it->second.first << " " << msg << "\n";
      running.erase(it);
    }
    ::sigaction(SIGINT, &old_int, nullptr);
    ::sigaction(SIGTERM, &old_term, nullptr);
    if (stopping) return 130;
    return failures ? 1 : 0;
  }
};

std::string opt_str(const json& l, const char* k) {
  if (!l.contains(k)) return "";
  const json& v = l[k];
  return v.is_string() ? v.get<std::string>() : v.dump();
}

class SlurmLauncher : public Launcher {
 public:
  int launch(Sweep& sw, const std::vector<int>& todo, const SweepOptions& opt) override {
    if (todo.empty()) {
      std::cerr << "sweep " << sw.dir.string() << ": every trial is done; nothing to submit\n";
      return 0;
    }
    std::string script = slurm_script(sw, todo, opt);
    if (opt.dry_run) {
      std::cout << script;
      return 0;
    }
    fs::create_directories(sw.dir / "slurm");
    fs::path file = sw.dir / "sweep.sbatch";
    write_file_atomic(file, script);
    fs::permissions(file, fs::perms::owner_exec, fs::perm_options::add);
    std::string sbatch = opt_str(sw.spec.launcher, "sbatch");
    if (sbatch.empty()) sbatch = "sbatch";
    std::string cmd =
        shell_quote(sbatch) + " --parsable" + (opt.wait ? " --wait" : "") + " " + shell_quote(file.string());
    // Mark the trials queued before submitting: with --wait the tasks start (and update the
    // manifest) before sbatch returns.
    update_manifest(sw.dir, [&](json& m) {
      for (int k : todo)
        if (json* r = find_trial(m, k)) (*r)["status"] = "queued";
    });
    if (!opt.quiet)
      std::cerr << "sweep " << sw.dir.string() << ": submitting " << todo.size() << " trial(s): " << cmd << "\n";
    FILE* p = ::popen((cmd + " 2>&1").c_str(), "r");
    if (!p) throw Error("cannot run " + sbatch);
    std::string out;
    char buf[512];
    std::size_t n;
    while ((n = std::fread(buf, 1, sizeof buf, p)) > 0) out.append(buf, n);
    int st = ::pclose(p);
    int code = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
    std::string job;
    {
      std::stringstream ss(out);
      std::string l;
      while (std::getline(ss, l)) {
        l = trim(l);
        if (!l.empty() && std::isdigit(static_cast<unsigned char>(l[0]))) job = l.substr(0, l.find(';'));
      }
    }
    if (job.empty()) {
      update_manifest(sw.dir, [&](json& m) {
        for (int k : todo)
          if (json* r = find_trial(m, k); r && r->value("status", "") == "queued") (*r)["status"] = "pending";
      });
      throw Error("sbatch failed (exit " + std::to_string(code) + "): " + trim(out));
    }
    update_manifest(sw.dir, [&](json& m) {
      m["slurm"]["jobs"].push_back(
          {{"job_id", job}, {"submitted", detail::utc_now()}, {"trials", todo}, {"script", file.string()}});
      for (int k : todo)
        if (json* r = find_trial(m, k); r && r->value("status", "") == "queued") (*r)["slurm_job_id"] = job;
    });
    std::cout << job << "\n";
    if (!opt.quiet) {
      if (opt.wait)
        std::cerr << "slurm job " << job << " finished (sbatch exit " << code << ")\n";
      else
        std::cerr << "submitted slurm array job " << job << " (squeue -j " << job
                  << "); when it is done: runner report " << sw.dir.string() << "\n";
    }
    if (!opt.wait) return 0;
    // sbatch --wait: the job is over; trials still queued never ran (cancelled, node failure).
    int failed = 0;
    update_manifest(sw.dir, [&](json& m) {
      for (int k : todo)
        if (json* r = find_trial(m, k)) {
          std::string s = r->value("status", "");
          if (s == "queued" || s == "running") {
            if (trial_run_complete(sw.dir / ("trial_" + std::to_string(k))))
              (*r)["status"] = "done";
            else {
              (*r)["status"] = "failed";
              (*r)["error"] = "the slurm task ended without recording the trial (see " + (sw.dir / "slurm").string() +
                              "/" + job + "_" + std::to_string(k) + ".out)";
            }
          }
          if (r->value("status", "") != "done") ++failed;
        }
    });
    return failed ? 1 : 0;
  }
};

}  // namespace

std::string slurm_array_ranges(const std::vector<int>& indices) {
  std::vector<int> v = indices;
  std::sort(v.begin(), v.end());
  v.erase(std::unique(v.begin(), v.end()), v.end());
  std::string s;
  for (std::size_t i = 0; i < v.size();) {
    std::size_t j = i;
    while (j + 1 < v.size() && v[j + 1] == v[j] + 1) ++j;
    if (!s.empty()) s += ",";
    s += std::to_string(v[i]);
    if (j > i) s += "-" + std::to_string(v[j]);
    i = j + 1;
  }
  return s;
}

// Every value written into the sbatch script must stay on its line: a newline (from a file or
// experiment name, or an option) would start a line of its own, which bash would run.
static void check_script_value(const std::string& what, const std::string& v) {
  for (unsigned char c : v)
    if (c < 0x20 || c == 0x7f)
      throw Error("slurm launcher: " + what + " contains a control character (e.g. a newline), which is not " +
                  "allowed in the batch script: '" + printable(v) + "'");
}

std::string slurm_script(const Sweep& sw, const std::vector<int>& trials, const SweepOptions& opt) {
  const json& l = sw.spec.launcher;
  check_script_value("the sweep id", sw.id);
  check_script_value("the sweep directory", sw.dir.string());
  for (const char* k :
       {"job_name", "max_parallel", "cpus", "mem", "time", "partition", "account", "qos", "gpus", "runner"})
    check_script_value(k, opt_str(l, k));
  for (const char* k : {"sbatch_args", "setup"})
    if (l.contains(k) && l[k].is_array())
      for (const auto& a : l[k]) check_script_value(k, a.is_string() ? a.get<std::string>() : a.dump());
  check_script_value("the runner path", opt.runner.string());
  for (const auto& p : opt.plugin_dirs) check_script_value("--plugin-path", p.string());
  std::ostringstream s;
  s << "#!/bin/bash\n";
  s << "# Slurm array job for sweep " << sw.id << " (" << trials.size() << " of " << sw.spec.trials.size()
    << " trial(s)), written by `runner sweep`.\n";
  s << "# One array index per trial; each task runs `runner sweep SWEEP_DIR --trial K`, which records\n";
  s << "# the trial in " << (sw.dir / "sweep.json").string() << ".\n";
  std::string name = opt_str(l, "job_name");
  s << "#SBATCH --job-name=" << (name.empty() ? "sweep-" + sw.spec.name : name) << "\n";
  std::string array = slurm_array_ranges(trials);
  std::string throttle = opt_str(l, "max_parallel");
  int par = opt.parallel > 0 ? opt.parallel : 0;
  if (par > 0) throttle = std::to_string(par);
  if (!throttle.empty()) array += "%" + throttle;
  s << "#SBATCH --array=" << array << "\n";
  std::string cpus = opt_str(l, "cpus");
  s << "#SBATCH --cpus-per-task=" << (cpus.empty() ? std::to_string(sw.trial_threads) : cpus) << "\n";
  if (auto v = opt_str(l, "mem"); !v.empty()) s << "#SBATCH --mem=" << v << "\n";
  if (auto v = opt_str(l, "time"); !v.empty()) s << "#SBATCH --time=" << v << "\n";
  if (auto v = opt_str(l, "partition"); !v.empty()) s << "#SBATCH --partition=" << v << "\n";
  if (auto v = opt_str(l, "account"); !v.empty()) s << "#SBATCH --account=" << v << "\n";
  if (auto v = opt_str(l, "qos"); !v.empty()) s << "#SBATCH --qos=" << v << "\n";
  if (auto v = opt_str(l, "gpus"); !v.empty()) s << "#SBATCH --gpus-per-task=" << v << "\n";
  s << "#SBATCH --output=" << (sw.dir / "slurm").string() << "/%A_%a.out\n";
  if (l.contains("sbatch_args") && l["sbatch_args"].is_array())
    for (const auto& a : l["sbatch_args"]) s << "#SBATCH " << a.get<std::string>() << "\n";
  s << "set -euo pipefail\n";
  if (l.contains("setup") && l["setup"].is_array())
    for (const auto& a : l["setup"]) s << a.get<std::string>() << "\n";
  fs::path runner = opt_str(l, "runner").empty() ? opt.runner : fs::path(opt_str(l, "runner"));
  s << "exec " << shell_quote(runner.string()) << " sweep " << shell_quote(sw.dir.string())
    << " --trial \"$SLURM_ARRAY_TASK_ID\"";
  for (const auto& p : opt.plugin_dirs) s << " --plugin-path " << shell_quote(fs::absolute(p).string());
  s << "\n";
  return s.str();
}

void register_launcher(const std::string& name, LauncherFactory factory) {
  std::lock_guard lk(g_launcher_mu);
  launcher_table()[name] = std::move(factory);
}

namespace {
void register_builtin_launchers() {
  static std::once_flag once;
  std::call_once(once, [] {
    launcher_table().emplace("local", [] { return std::make_unique<LocalLauncher>(); });
    launcher_table().emplace("slurm", [] { return std::make_unique<SlurmLauncher>(); });
  });
}
}  // namespace

std::vector<std::string> launcher_names() {
  register_builtin_launchers();
  std::lock_guard lk(g_launcher_mu);
  std::vector<std::string> n;
  for (const auto& [k, _] : launcher_table()) n.push_back(k);
  return n;
}

std::unique_ptr<Launcher> make_launcher(const std::string& name) {
  register_builtin_launchers();
  std::lock_guard lk(g_launcher_mu);
  auto it = launcher_table().find(name);
  if (it == launcher_table().end()) {
    std::string known;
    for (const auto& [k, _] : launcher_table()) known += (known.empty() ? "" : ", ") + k;
    throw Error("unknown launcher '" + name + "' (known: " + known + ")");
  }
  return it->second();
}

// --- the sweep ------------------------------------------------------------------------------------

int run_sweep(const SweepSpec& spec, PluginRegistry& registry, const SweepOptions& opt) {
  std::string lname = !opt.launcher.empty() ? opt.launcher : spec.launcher.value("name", std::string("local"));
  auto launcher = make_launcher(lname);
  Sweep sw = prepare_sweep(spec, registry, opt);
  std::vector<int> todo;
  int skipped = 0, invalid = 0;
  json m = fs::exists(sw.dir / "sweep.json") ? read_manifest(sw.dir) : json::object();
  for (const auto& t : sw.spec.trials) {
    std::string status = "pending";
    if (m.contains("trials"))
      if (json* r = find_trial(m, t.index)) status = r->value("status", "pending");
    if (status == "invalid") {
      ++invalid;
      if (!opt.quiet && !opt.dry_run)
        std::cerr << "trial " << t.index << ": " << (*find_trial(m, t.index))["error"].get<std::string>() << "\n";
      continue;
    }
    if (trial_run_complete(sw.dir / ("trial_" + std::to_string(t.index)))) {
      ++skipped;
      if (status != "done" && !opt.dry_run)
        update_manifest(sw.dir, [&](json& mm) {
          if (json* r = find_trial(mm, t.index)) {
            (*r)["status"] = "done";
            (*r)["error"] = nullptr;
            json summary = json::parse(read_file(sw.dir / ("trial_" + std::to_string(t.index)) / "summary.json"));
            json o = objective_value(summary, sw.spec.objective);
            (*r)["objective"] = o.is_number() ? o : json(nullptr);
          }
        });
      continue;
    }
    todo.push_back(t.index);
  }
  if (!opt.quiet && !opt.dry_run)
    std::cerr << "sweep " << sw.id << ": " << sw.spec.trials.size() << " trial(s): " << skipped << " already done, "
              << invalid << " invalid, " << todo.size() << " to run (" << lname << " launcher)\n";
  std::optional<FileLock> lock;
  if (!opt.dry_run && lname == "local") {
    lock.emplace(sw.dir / ".sweep.lock", true);
    if (!lock->held()) throw Error(sw.dir.string() + ": another `runner sweep` is running this sweep");
  }
  int rc = launcher->launch(sw, todo, opt);
  bool waited = lname == "local" || opt.wait;
  if (opt.report && !opt.dry_run && waited && rc != 130) {
    try {
      write_sweep_report(sw.dir);
      if (!opt.quiet) std::cerr << "sweep report: " << (sw.dir / "report" / "report.md").string() << "\n";
    } catch (const std::exception& e) {
      std::cerr << "warning: sweep report failed: " << e.what() << "\n";
    }
  }
  if (!opt.dry_run && !opt.quiet) std::cout << sw.dir.string() << "\n";
  if (rc == 0 && invalid > 0) rc = 1;
  return rc;
}

}  // namespace il
