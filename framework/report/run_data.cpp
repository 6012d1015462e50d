// Reading a run directory for a report: which stage is what (by the metric keys and files it
// wrote, and the roles the spec declares with `compare:`), the evaluations with their per-episode
// rewards and the env's episode metrics, what trained each evaluated policy. No plugin, stage or
// info key is known by name here.
#include <algorithm>
#include <cmath>
#include <set>
#include <stdexcept>

#include "il/error.h"
#include "il/files.h"
#include "il/report/run_data.h"

namespace il::report {

namespace {

json load_json(const fs::path& path, bool required, const std::string& why) {
  if (!entry_exists(path)) {
    if (required) throw Error(path.string() + ": missing (" + why + ")");
    return json();
  }
  const std::string text = read_file(path);  // names the file; refuses a FIFO, a device, a loop
  json j = json::parse(text, nullptr, false);
  if (j.is_discarded()) throw Error(path.string() + ": malformed JSON (" + why + ")");
  if (!j.is_object()) throw Error(path.string() + ": malformed: not a JSON object (" + why + ")");
  return j;
}

std::optional<double> number(const json& j, const std::string& key) {
  if (j.is_object() && j.contains(key) && j[key].is_number()) return j[key].get<double>();
  return std::nullopt;
}

// "@stage/output" -> stage ("" if not a reference).
std::string ref_stage(const std::string& ref) {
  if (ref.empty() || ref[0] != '@') return "";
  std::string body = ref.substr(1);
  return body.substr(0, body.find('/'));
}

}  // namespace

std::optional<double> RunData::stage_number(const std::string& stage, const std::string& key) const {
  if (stage.empty() || !summary.contains("stages") || !summary["stages"].contains(stage)) return std::nullopt;
  return number(summary["stages"][stage], key);
}

bool RunData::logged(const std::string& stage, const std::string& key) const {
  for (const auto& r : metrics)
    if (r.stage == stage)
      for (const auto& [k, v] : r.values)
        if (k == key) return true;
  return false;
}

std::string RunData::first_stage_logging(const std::string& key) const {
  for (const auto& s : stages)
    if (logged(s, key)) return s;
  return "";
}

RunData load_run_checked(const fs::path& dir_in);

RunData load_run(const fs::path& dir_in) {
  try {
    return load_run_checked(dir_in);
  } catch (const Error&) {
    throw;
  } catch (const std::exception& e) {  // a JSON/YAML value of an unexpected type
    throw Error(dir_in.string() +
                ": unexpected content in summary.json / state.json / spec.yaml / eval.json: " + e.what());
  }
}

RunData load_run_checked(const fs::path& dir_in) {
  RunData run;
  run.dir = dir_in;
  if (!fs::is_directory(run.dir)) throw Error(run.dir.string() + ": not a directory");
  const std::string need = "a run directory holds summary.json and metrics.jsonl";
  run.summary = load_json(run.dir / "summary.json", true, need);
  if (!run.summary.contains("stages") || !run.summary["stages"].is_object())
    throw Error((run.dir / "summary.json").string() + ": malformed: no 'stages' object");
  run.state = load_json(run.dir / "state.json", false, "run state");

  fs::path mpath = run.dir / "metrics.jsonl";
  if (!entry_exists(mpath)) throw Error(mpath.string() + ": missing (" + need + ")");
  try {
    run.metrics = read_metrics(mpath);
  } catch (const Error&) {
    throw;
  } catch (const std::exception& e) {
    throw Error(mpath.string() + ": malformed metrics: " + e.what());
  }
  if (run.metrics.empty() && fs::file_size(mpath) > 0)
    throw Error(mpath.string() + ": malformed: no readable metrics record");

  if (entry_exists(run.dir / "spec.yaml")) {
    try {
      run.spec = YAML::Load(read_file(run.dir / "spec.yaml"));
      if (!run.spec.IsMap()) throw std::runtime_error("not a mapping");
    } catch (const std::exception& e) {
      run.notes.push_back("spec.yaml unreadable (" + std::string(e.what()) + "): stage parameters unknown");
      run.spec = YAML::Node();
    }
  }

  // Stage order: the spec's list, then whatever else summary/state/metrics name.
  std::set<std::string> seen;
  auto add_stage = [&](const std::string& s) {
    if (!s.empty() && seen.insert(s).second) run.stages.push_back(s);
  };
  if (run.spec && run.spec["stages"] && run.spec["stages"].IsSequence())
    for (const auto& s : run.spec["stages"]) add_stage(s.as<std::string>(""));
  for (const auto& [k, v] : run.summary["stages"].items()) add_stage(k);
  if (run.state.is_object() && run.state.contains("stages") && run.state["stages"].is_object())
    for (const auto& [k, v] : run.state["stages"].items()) add_stage(k);
  for (const auto& r : run.metrics) add_stage(r.stage);
  for (const auto& s : run.stages) {
    std::string p;
    const json& ss = run.summary["stages"];
    if (ss.contains(s) && ss[s].is_object() && ss[s].contains("plugin") && ss[s]["plugin"].is_string())
      p = ss[s]["plugin"];
    else if (run.state.is_object() && run.state.contains("stages") && run.state["stages"].contains(s) &&
             run.state["stages"][s].value("plugin", json()).is_string())
      p = run.state["stages"][s]["plugin"];
    else if (run.spec && run.spec[s] && run.spec[s].IsMap() && run.spec[s]["plugin"])
      p = run.spec[s]["plugin"].as<std::string>("");
    run.plugin[s] = p;
  }

  // Declared roles: the spec's `compare: {role: stage, ...}`, in its order.
  std::vector<std::string> role_order;
  if (run.spec && run.spec["compare"] && run.spec["compare"].IsMap())
    for (const auto& kv : run.spec["compare"]) {
      const std::string role = kv.first.as<std::string>(""), stage = kv.second.as<std::string>("");
      if (role.empty() || stage.empty() || run.roles.count(stage)) continue;
      run.roles[stage] = role;
      role_order.push_back(role);
    }

  // Evaluations.
  std::vector<EvalInfo> evals;
  for (const auto& s : run.stages) {
    const json& ss = run.summary["stages"].value(s, json::object());
    // An evaluation: a stage with an 'eval' output, or whose summary has the evaluation figures.
    const bool eval_output = run.state.is_object() && run.state.contains("stages") && run.state["stages"].contains(s) &&
                             run.state["stages"][s].value("outputs", json::object()).contains("eval");
    const bool is_eval = eval_output || (ss.is_object() && ss.contains("mean_reward") && ss.contains("ci95_low"));
    if (!is_eval) continue;
    EvalInfo e;
    e.stage = s;
    // eval.json: the recorded artifact, else the usual names.
    std::vector<fs::path> cands;
    if (run.state.is_object() && run.state.contains("stages") && run.state["stages"].contains(s)) {
      const json& outs = run.state["stages"][s].value("outputs", json::object());
      if (outs.is_object() && outs.contains("eval") && outs["eval"].is_string()) {
        // A path read back from state.json: it must stay inside the run directory.
        cands.push_back(inside_dir(run.dir, outs["eval"].get<std::string>(),
                                   (run.dir / "state.json").string() + ": stage '" + s + "' output 'eval'"));
      }
    }
    cands.push_back(run.dir / s / "eval.json");
    cands.push_back(run.dir / s / "eval");
    json ej;
    for (const auto& c : cands)
      if (entry_exists(c) && special_file_kind(c) != "a directory") {  // a FIFO or a device is an error
        ej = load_json(c, true, "evaluation record");
        e.eval_json = c;
        break;
      }
    const json& src = ej.is_object() ? ej : ss;
    if (!number(src, "mean_reward")) {
      if (ss.value("status", "") != "done") continue;  // failed or not run: nothing to report
      throw Error((e.eval_json.empty() ? run.dir / "summary.json" : e.eval_json).string() + ": stage " + s +
                  ": evaluation without mean_reward");
    }
    e.mean = *number(src, "mean_reward");
    e.std = number(src, "std_reward").value_or(std::nan(""));
    e.ci_lo = number(src, "ci95_low").value_or(std::nan(""));
    e.ci_hi = number(src, "ci95_high").value_or(std::nan(""));
    e.episodes = static_cast<int64_t>(number(src, "episodes").value_or(0));
    e.mean_length = number(src, "mean_length");
    if (src.contains("episode_metrics") && src["episode_metrics"].is_array())
      for (const auto& m : src["episode_metrics"]) {
        if (!m.is_object() || !m.contains("key") || !m["key"].is_string()) continue;
        MetricValue v;
        v.key = m["key"];
        v.label = m.contains("label") && m["label"].is_string() ? m["label"].get<std::string>() : v.key;
        v.rate = m.contains("kind") && m["kind"] == "rate";
        v.mean = number(m, "mean");
        e.metrics.push_back(std::move(v));
      }
    if (ej.is_object() && ej.contains("per_episode") && ej["per_episode"].is_array())
      for (const auto& ep : ej["per_episode"]) {
        if (auto r = number(ep, "reward")) e.rewards.push_back(*r);
        if (auto sd = number(ep, "seed")) e.seeds.push_back(static_cast<int64_t>(*sd));
      }
    if (e.episodes == 0) e.episodes = static_cast<int64_t>(e.rewards.size());

    // What was evaluated: the spec's checkpoint reference, else eval.json's checkpoint path.
    YAML::Node st = run.spec && run.spec[s] && run.spec[s].IsMap() ? run.spec[s] : YAML::Node();
    std::string ck_ref = st && st["checkpoint"] ? st["checkpoint"].as<std::string>("") : "";
    e.source_stage = ref_stage(ck_ref);
    if (!e.source_stage.empty() && run.state.is_object() && run.state.contains("stages") &&
        run.state["stages"].contains(e.source_stage)) {
      const json& outs = run.state["stages"][e.source_stage].value("outputs", json::object());
      std::string want = ck_ref.find('/') != std::string::npos ? ck_ref.substr(ck_ref.find('/') + 1) : "policy";
      if (outs.is_object() && outs.contains(want) && outs[want].is_string()) {
        fs::path p = outs[want].get<std::string>();
        e.checkpoint = p.is_absolute() ? p : run.dir / p;
      }
    }
    if (e.source_stage.empty() && !ck_ref.empty()) e.checkpoint = ck_ref;
    std::string ck_path = ej.is_object() ? ej.value("checkpoint", "") : "";
    const bool plugin_policy = st && st["policy"] && ck_ref.empty();
    if (e.source_stage.empty() && !ck_path.empty() && !plugin_policy) {
      std::string parent = fs::path(ck_path).parent_path().filename().string();
      if (run.plugin.count(parent)) e.source_stage = parent;
      if (e.checkpoint.empty())
        e.checkpoint = run.plugin.count(parent) ? run.dir / parent / fs::path(ck_path).filename() : fs::path(ck_path);
    }
    if (plugin_policy) e.policy = st["policy"];
    if (st && st["env"])
      e.env = st["env"];
    else if (run.spec && run.spec["env"])
      e.env = run.spec["env"];

    const std::string src_plugin = e.source_stage.empty() ? "" : run.plugin[e.source_stage];
    e.role = run.roles.count(s) ? run.roles[s] : "";
    std::string pol = ej.is_object() ? ej.value("policy", "") : "";
    if (pol.empty() && e.policy && e.policy["plugin"]) pol = e.policy["plugin"].as<std::string>("");
    e.policy_name = pol;
    e.title = e.role.empty() ? s : e.role;  // title_roles() gives a role its report plugin's title
    if (!src_plugin.empty())
      e.method = src_plugin;
    else if (!pol.empty())
      e.method = "scripted (" + pol + ")";
    else
      e.method = "unknown";
    e.label = e.title + (!pol.empty() && !e.role.empty() ? " (" + pol + ")" : "");
    e.wall = run.stage_number(e.source_stage, "wall_time_s");

    // Expert labels the training used: what the training stage reports ('labels' in its
    // summary, else its last */labels metric), else the transitions of the datasets it read
    // ('@stage/...' inputs whose stage reports 'transitions'), else none (e.g. reinforcement
    // learning); 0 for a policy plugin; unknown ("—") for a checkpoint this run did not train.
    if (!e.source_stage.empty()) {
      const std::string& t = e.source_stage;
      e.labels = run.stage_number(t, "labels");
      if (!e.labels)
        for (const auto& r : run.metrics)
          if (r.stage == t)
            for (const auto& [k, v] : r.values)
              if (k.size() > 7 && k.compare(k.size() - 7, 7, "/labels") == 0) e.labels = v;
      YAML::Node ts = run.spec && run.spec[t] && run.spec[t].IsMap() ? run.spec[t] : YAML::Node();
      if (!e.labels && ts)
        for (const auto& kv : ts) {
          if (!kv.second.IsScalar()) continue;
          const std::string in = ref_stage(kv.second.Scalar());
          if (auto n = run.stage_number(in, "transitions")) e.labels = e.labels.value_or(0) + *n;
        }
      if (!e.labels) e.labels = 0;  // trained without expert labels (e.g. reinforcement learning)
    } else if (plugin_policy) {
      e.labels = 0;  // a policy plugin (a scripted expert) learns from no labels
    }
    evals.push_back(std::move(e));
  }
  role_order.push_back("");  // then the evaluations without a role
  for (const auto& role : role_order)
    for (auto& e : evals)
      if (e.role == role) run.evals.push_back(e);
  return run;
}

}  // namespace il::report
