// A prepared sweep: the trial command lines, the objective checked against the base spec, every
// trial validated, the sweep directory and its manifest (created, merged or reopened).
#include <algorithm>
#include <cstdio>
#include <set>

#include "il/error.h"
#include "il/files.h"
#include "il/registry.h"
#include "il/spec.h"
#include "il/sweep/manifest.h"
#include "il/sweep/sweep.h"
#include "provenance.h"
#include "util.h"

namespace il {

using nlohmann::json;
using sweep_detail::fnv1a;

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

// The objective is a path into each trial's summary.json, stages.<stage>.<key>: a stage that the
// base spec does not have is a mistake found now, before any trial runs. No objective is allowed
// (a plain multirun, as in Hydra): the trials run and the report has no best setting.
void check_objective(const SweepSpec& spec, const ExperimentSpec& base) {
  if (spec.objective.empty()) return;
  const std::string where = spec.file + ": objective '" + spec.objective + "'";
  std::vector<std::string> parts;
  for (std::size_t a = 0;;) {
    std::size_t b = spec.objective.find('.', a);
    parts.push_back(spec.objective.substr(a, b == std::string::npos ? std::string::npos : b - a));
    if (b == std::string::npos) break;
    a = b + 1;
  }
  std::string names;
  for (const auto& st : base.stages) names += (names.empty() ? "" : ", ") + st.name;
  if (parts.size() < 3 || parts[0] != "stages" ||
      std::any_of(parts.begin(), parts.end(), [](auto& p) { return p.empty(); }))
    throw Error(where + ": expected stages.<stage>.<key>, a number in each trial's summary.json (stages of " +
                spec.base.string() + ": " + names + ")");
  if (!base.stage(parts[1]))
    throw Error(where + ": no stage '" + parts[1] + "' in " + spec.base.string() + " (its stages: " + names + ")");
}

}  // namespace

Sweep prepare_sweep(const SweepSpec& spec, PluginRegistry& registry, const SweepOptions& opt) {
  Sweep sw;
  sw.spec = spec;
  ExperimentSpec base = load_spec(spec.base, spec.fixed, registry);  // an invalid base stops the sweep
  check_objective(spec, base);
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

}  // namespace il
