#include "il/run.h"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include <spdlog/sinks/basic_file_sink.h>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>
#include <csignal>
#include <ctime>
#include <nlohmann/json.hpp>

#include "il/algorithm.h"
#include "il/checkpoint.h"
#include "il/env.h"
#include "il/files.h"
#include "il/policy.h"
#include "il/registry.h"
#include "il/stage.h"
#include "il/threadpool.h"
#include "log_sinks.h"
#include "provenance.h"
#include "run_state.h"

namespace il {

using nlohmann::json;

// --- run_experiment -----------------------------------------------------------------------------

// FNV-1a, 64 bit, as hex: detects an accidental edit of a file whose hash was recorded.
static std::string text_hash(const std::string& text) {
  uint64_t h = 1469598103934665603ull;
  for (unsigned char c : text) h = (h ^ c) * 1099511628211ull;
  char buf[20];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

// Creates results/<experiment>/<UTC time>-seed<S>[-K]/ with mkdir(2), which fails if the folder
// exists: two runs started in the same second get different folders, never a shared one.
static fs::path claim_new_run_dir(const fs::path& experiment_dir, int64_t seed) {
  std::time_t now = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&now, &tm);
  char buf[64];
  std::strftime(buf, sizeof buf, "%Y%m%d-%H%M%S", &tm);
  const std::string base = std::string(buf) + "-seed" + std::to_string(seed);
  for (int k = 1; k <= 10000; ++k) {
    const fs::path d = experiment_dir / (k == 1 ? base : base + "-" + std::to_string(k));
    if (::mkdir(d.c_str(), 0777) == 0) return d;
    if (errno != EEXIST) throw Error(d.string() + ": cannot create the run directory: " + std::strerror(errno));
  }
  throw Error(experiment_dir.string() + ": 10000 runs already started in this second; not creating another");
}

// An exclusive flock on <run_dir>/.lock for as long as a runner works in the directory: a second
// `runner run --run-dir` or `runner resume` of a run that is still running is refused.
class RunDirLock {
 public:
  explicit RunDirLock(const fs::path& run_dir) {
    const fs::path f = run_dir / ".lock";
    fd_ = ::open(f.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd_ < 0) throw Error(f.string() + ": cannot open the run's lock file: " + std::strerror(errno));
    if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
      ::close(fd_);
      throw Error(run_dir.string() + ": another runner process is working in this run directory; wait for it " +
                  "to finish (or stop it) before running or resuming here");
    }
  }
  ~RunDirLock() { ::close(fd_); }
  RunDirLock(const RunDirLock&) = delete;
  RunDirLock& operator=(const RunDirLock&) = delete;

 private:
  int fd_ = -1;
};

// The temporary files of write_file_atomic and AtomicFile (".<name>.tmp.<pid>.<n>") that a killed
// runner left behind. Only the lock holder works in a run directory, so every one is stale.
static void remove_stale_temporaries(const fs::path& run_dir) {
  std::vector<fs::path> stale;
  std::error_code ec;
  for (auto it = fs::recursive_directory_iterator(run_dir, ec); !ec && it != fs::recursive_directory_iterator();
       it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (name.size() > 1 && name[0] == '.' && name.find(".tmp.") != std::string::npos) {
      stale.push_back(it->path());
      it.disable_recursion_pending();
    }
  }
  for (const auto& p : stale) fs::remove_all(p, ec);
}

// The stage cache: <results_dir>/.cache/<plugin>-<key>/ holds a finished stage's outputs and
// summary. The key hashes what determines the outputs: the resolved component, the stage seed,
// the plugin ABI, and the size and mtime of every file path among the parameters.
static std::string cache_key(const StageSpec& st, uint64_t seed) {
  std::string text = component_to_yaml(st.component) + "\nseed " + std::to_string(seed) + "\nabi " +
                     std::to_string(IL_PLUGIN_ABI_VERSION);
  std::error_code ec;  // a path parameter that cannot be inspected (a loop) adds nothing to the key
  for (const auto& [k, v] : st.component.params.values())
    if (auto s = std::get_if<std::string>(&v); s && !s->empty() && fs::exists(*s, ec)) {
      auto t = fs::last_write_time(*s, ec).time_since_epoch().count();
      text += "\n" + k + " " + std::to_string(fs::is_regular_file(*s, ec) ? fs::file_size(*s, ec) : 0) + " " +
              std::to_string(t);
    }
  uint64_t h1 = 1469598103934665603ull, h2 = 0x9E3779B97F4A7C15ull;
  for (unsigned char c : text) h1 = (h1 ^ c) * 1099511628211ull, h2 = (h2 ^ c) * 0x100000001b3ull + 0x7f4a7c15;
  char buf[40];
  std::snprintf(buf, sizeof buf, "%016llx%016llx", static_cast<unsigned long long>(h1),
                static_cast<unsigned long long>(h2));
  return st.component.plugin + "-" + buf;
}

// Whether stage `only` (run alone) takes an artifact of stage `producer`.
static bool artifacts_needed_later(const ExperimentSpec& spec, const std::string& producer, const std::string& only) {
  const StageSpec* st = spec.stage(only);
  if (!st) return false;
  for (const auto& [k, v] : st->component.params.values())
    if (auto s = std::get_if<std::string>(&v); s && (*s == "@" + producer || s->rfind("@" + producer + "/", 0) == 0))
      return true;
  return false;
}

static void on_sigint(int) {
  if (StageContext::stop_requested()) std::_Exit(130);  // a second Ctrl-C stops at once
  StageContext::set_stop_requested(true);
}

// run_experiment without the end of run.json (see there); `record` is set once the directory is
// the run's.
static fs::path run_stages(const ExperimentSpec& spec, PluginRegistry& registry, const RunOptions& options,
                           std::unique_ptr<detail::RunRecord>& record) {
  fs::path run_dir = options.run_dir;
  if (run_dir.empty()) {
    fs::path exp_dir = fs::path(spec.results_dir) / spec.experiment;
    fs::create_directories(exp_dir);
    run_dir = claim_new_run_dir(exp_dir, spec.seed);
  } else if (!options.resume) {
    fs::create_directories(run_dir);
  }
  if (!fs::is_directory(run_dir)) throw Error(run_dir.string() + ": not a run directory");
  RunDirLock lock(run_dir);
  remove_stale_temporaries(run_dir);
  json state = json::object();
  if (options.resume) {
    if (!entry_exists(run_dir / "state.json")) throw Error(run_dir.string() + ": not a run directory (no state.json)");
    state = detail::read_run_state(run_dir / "state.json");
    std::string old_spec = read_file(run_dir / "spec.yaml");
    // spec.yaml is the resolved spec the run started with; state.json keeps its hash, so an edit of
    // spec.yaml after the start (which would change what the remaining stages do) is noticed.
    if (state.contains("spec_hash") && state["spec_hash"] != text_hash(old_spec))
      throw Error((run_dir / "spec.yaml").string() +
                  ": edited after the run started (its hash differs from state.json's); start a new run instead " +
                  "of resuming");
    if (old_spec != spec.resolved_yaml)
      throw Error(run_dir.string() +
                  ": the spec differs from the one this run was started with (spec.yaml); "
                  "start a new run instead of resuming");
  } else {
    if (entry_exists(run_dir / "state.json"))
      throw Error(run_dir.string() + ": already holds a run; use `runner resume`");
    write_file_atomic(run_dir / "spec.yaml", spec.resolved_yaml);
    state = {{"experiment", spec.experiment},
             {"spec_hash", text_hash(spec.resolved_yaml)},
             {"spec_file", spec.file},
             {"overrides", spec.overrides},
             {"stages", json::object()}};
  }

  if (options.resume && !options.only_stage.empty()) {
    // --only runs one stage again between others: its old records leave the logs first (the later
    // stages' stay, so no rewind to a mark can do it). The stage is marked not done before, so a
    // kill in between leaves a run whose plain resume runs that stage again.
    json& rec = state["stages"][options.only_stage];
    if (rec.is_object()) {
      rec["status"] = "running";
      rec.erase("metrics_mark");
      write_file_atomic(run_dir / "state.json", state.dump(2) + "\n");
    }
    detail::drop_stage_records(run_dir, options.only_stage);
  }

  // spdlog's fopen would block on a FIFO in log.txt's place and follow a symlink: checked first.
  if (const int fd = detail::open_append(run_dir / "log.txt"); fd >= 0)
    ::close(fd);
  else
    throw Error((run_dir / "log.txt").string() + ": cannot open for appending: " + std::strerror(errno));
  auto file_sink = std::make_shared<spdlog::sinks::basic_file_sink_mt>((run_dir / "log.txt").string(), false);
  auto console = std::make_shared<spdlog::sinks::stderr_color_sink_mt>();
  auto log = std::make_shared<spdlog::logger>("run", spdlog::sinks_init_list{console, file_sink});
  log->set_pattern("[%Y-%m-%d %H:%M:%S.%e] [%^%l%$] %v");
  log->flush_on(spdlog::level::info);
  auto previous_default = spdlog::default_logger();
  spdlog::set_default_logger(log);
  struct RestoreLogger {
    std::shared_ptr<spdlog::logger> prev;
    ~RestoreLogger() { spdlog::set_default_logger(prev); }
  } restore{previous_default};

  MetricsWriter metrics(run_dir / "metrics.jsonl");
  for (const auto& name : spec.logging)
    if (auto sink = detail::make_log_sink(name, run_dir)) metrics.add_sink(std::move(sink));
  auto old_handler = std::signal(SIGINT, on_sigint);
  struct RestoreSignal {
    void (*h)(int);
    ~RestoreSignal() { std::signal(SIGINT, h); }
  } restore_signal{old_handler};
  StageContext::set_stop_requested(false);

  int threads = spec.threads > 0 ? static_cast<int>(spec.threads) : hardware_threads();
  record = std::make_unique<detail::RunRecord>(run_dir, spec, threads, registry, options.resume);
  log->info("run {} ({} stage(s)) in {}", spec.experiment, spec.stages.size(), run_dir.string());

  // summary.json is derived from state.json (each stage's record keeps its summary) and rewritten
  // after it, so a kill between the two writes is repaired by the next one. A state.json from
  // before that kept no summaries: the old summary.json fills in.
  json legacy_summary;
  if (options.resume && entry_exists(run_dir / "summary.json")) {
    try {
      legacy_summary = json::parse(read_file(run_dir / "summary.json"));
    } catch (const std::exception&) {
      legacy_summary = json();  // rebuilt from state.json below
    }
  }
  const auto summary_of_state = [&] {
    json summary = {{"experiment", spec.experiment},
                    {"run_dir", run_dir.string()},
                    {"seed", spec.seed},
                    {"stages", json::object()}};
    for (const auto& st : spec.stages) {
      const json& rec = state["stages"].contains(st.name) ? state["stages"][st.name] : json();
      if (rec.is_object() && rec.contains("summary"))
        summary["stages"][st.name] = rec["summary"];
      else if (legacy_summary.is_object() && legacy_summary.contains("stages") &&
               legacy_summary["stages"].is_object() && legacy_summary["stages"].contains(st.name))
        summary["stages"][st.name] = legacy_summary["stages"][st.name];
    }
    return summary;
  };

  std::vector<std::pair<std::string, fs::path>> artifacts;
  bool rerun = false;
  auto save_state = [&] {
    write_file_atomic(run_dir / "state.json", state.dump(2) + "\n");
    write_file_atomic(run_dir / "summary.json", summary_of_state().dump(2) + "\n");
  };
  for (const auto& st : spec.stages) {
    if (st.name == options.from_stage) rerun = true;
    // read_run_state checked every record's shape. A stage that never started has none (null).
    json& rec = state["stages"][st.name];
    const std::string status = rec.is_object() ? rec["status"].get<std::string>() : "";
    bool skip_other = !options.only_stage.empty() && st.name != options.only_stage;
    if (skip_other && status != "done") {
      if (artifacts_needed_later(spec, st.name, options.only_stage))
        throw Error("--only " + options.only_stage + ": stage '" + st.name + "' has not completed; run it first");
      continue;
    }
    if (options.resume && ((!rerun && status == "done" && st.name != options.only_stage) || skip_other)) {
      if (!rec.is_object() || !rec.contains("outputs"))
        throw Error((run_dir / "state.json").string() + ": stages." + st.name + ".outputs: expected an object");
      for (auto it = rec["outputs"].begin(); it != rec["outputs"].end(); ++it) {
        // Read back from disk: the path must stay inside the run directory.
        artifacts.emplace_back(st.name + "/" + it.key(),
                               inside_dir(run_dir, it->get<std::string>(),
                                          (run_dir / "state.json").string() + ": stage '" + st.name + "' output '" +
                                              printable(it.key()) + "'"));
      }
      log->info("stage {}: already done, skipped", st.name);
      continue;
    }
    const uint64_t stage_seed = mix_seed(static_cast<uint64_t>(spec.seed), st.name);
    fs::path cache_dir = fs::path(spec.results_dir) / ".cache" / cache_key(st, stage_seed);
    json cached;
    if (st.cache && entry_exists(cache_dir / "stage.json")) {
      // The entry is read back from disk: anything malformed (or naming a path outside the entry)
      // is ignored with a warning and the stage runs again.
      try {
        cached = detail::read_cache_entry(cache_dir);
      } catch (const std::exception& e) {
        log->warn("stage {}: ignoring the malformed cache entry {}: {}", st.name, (cache_dir / "stage.json").string(),
                  error_message(e));
        cached = json();
      }
    }
    if (cached.is_object()) {
      json outs = json::object();
      fs::create_directories(run_dir / st.name);
      for (auto it = cached["outputs"].begin(); it != cached["outputs"].end(); ++it) {
        fs::path dst = run_dir / st.name / it->get<std::string>();
        fs::remove_all(dst);
        fs::copy(cache_dir / it->get<std::string>(), dst, fs::copy_options::recursive);
        outs[it.key()] = fs::relative(dst, run_dir).string();
        artifacts.emplace_back(st.name + "/" + it.key(), dst);
      }
      json s = cached["summary"];
      s["cached_from"] = cache_dir.string();
      rec = {{"status", "done"},
             {"plugin", st.component.plugin},
             {"outputs", outs},
             {"cached_from", cache_dir.string()},
             {"summary", s}};
      save_state();
      log->info("stage {}: reused the cached outputs of an identical run ({})", st.name, cache_dir.string());
      continue;
    }
    // The journal. A stage resumed after a kill (or a failure) continues from its checkpoint if
    // it made one, else from its start: the metrics go back to that point. A stage run anew
    // (--from, --only) starts without a checkpoint; --from also drops the records of the stages it
    // reruns.
    const bool continuing =
        options.resume && !rerun && options.only_stage.empty() && rec.is_object() && status != "done";
    const fs::path checkpoint = run_dir / st.name / "checkpoint";
    json journal;
    if (continuing && entry_exists(checkpoint)) {
      try {
        journal = detail::read_checkpoint_journal(checkpoint / StageContext::kJournalFile);
      } catch (const std::exception& e) {
        log->warn("stage {}: the checkpoint's journal {} is unusable ({}); the stage starts again", st.name,
                  (checkpoint / StageContext::kJournalFile).string(), error_message(e));
        journal = json();
        fs::remove_all(checkpoint);
      }
    } else if (!continuing) {
      fs::remove_all(checkpoint);
    }
    const json start_mark = rec.is_object() && rec.contains("metrics_mark") ? rec["metrics_mark"] : json();
    if (journal.is_object() && !journal["metrics"].is_null()) {
      metrics.rewind(journal["metrics"]);
      log->info("stage {}: continuing from its checkpoint", st.name);
    } else if ((continuing || st.name == options.from_stage) && !start_mark.is_null()) {
      metrics.rewind(start_mark);
    }

    log->info("stage {} ({}): started", st.name, st.component.plugin);
    rec = {{"status", "running"},
           {"plugin", st.component.plugin},
           {"metrics_mark", continuing && !start_mark.is_null() ? start_mark : metrics.mark()}};
    save_state();
    auto t0 = std::chrono::steady_clock::now();
    StageContext ctx(st.name, st.component.params, stage_seed, threads, run_dir, registry, &metrics, log, &artifacts);
    if (journal.is_object()) ctx.summary() = journal["summary"];
    try {
      auto alg = registry.create_as<Algorithm>(st.component);
      alg->run(ctx);
      if (StageContext::stop_requested())
        throw Error("interrupted (Ctrl-C); resume with: runner resume " + run_dir.string());
    } catch (const std::exception& e) {
      const std::string msg = error_message(e);
      double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      const json mark = rec["metrics_mark"];
      rec = {{"status", "failed"},   {"plugin", st.component.plugin},
             {"error", msg},         {"wall_time_s", wall},
             {"metrics_mark", mark}, {"summary", {{"status", "failed"}, {"error", msg}}}};
      try {
        save_state();
      } catch (const std::exception& e2) {
        // A full disk fails the stage and then this write: report both; the record of the start
        // ("running") stays, and resume treats it as the failure it was.
        throw Error("stage '" + st.name + "' failed: " + msg +
                    "; recording the failure failed too: " + error_message(e2));
      }
      log->error("stage {} failed after {:.1f} s: {}", st.name, wall, msg);
      throw Error("stage '" + st.name + "' failed: " + msg);
    }
    double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    json outs = json::object();
    for (const auto& [name, path] : ctx.outputs()) {
      if (!fs::exists(path))
        throw Error("stage '" + st.name + "' declared output '" + name + "' but did not write " + path.string());
      outs[name] = fs::relative(path, run_dir).string();
      artifacts.emplace_back(st.name + "/" + name, path);
    }
    json s = ctx.summary();
    s["status"] = "done";
    s["plugin"] = st.component.plugin;
    s["wall_time_s"] = wall;
    rec = {{"status", "done"},    {"plugin", st.component.plugin},       {"outputs", outs},
           {"wall_time_s", wall}, {"metrics_mark", rec["metrics_mark"]}, {"summary", s}};
    save_state();
    if (st.cache) {
      // Copied into a temporary folder and renamed, so a cache entry is complete or absent. The
      // stage is done either way: a failure here (a full disk) is a warning, and the folder goes.
      const fs::path tmp = cache_dir.string() + ".tmp." + std::to_string(::getpid());
      try {
        fs::remove_all(tmp);
        fs::create_directories(tmp);
        json names = json::object();
        for (const auto& [name, path] : ctx.outputs()) {
          fs::copy(path, tmp / path.filename(), fs::copy_options::recursive);
          names[name] = path.filename().string();
        }
        write_file_atomic(tmp / "stage.json",
                          json{{"outputs", names}, {"summary", s}, {"spec", component_to_yaml(st.component)}}.dump(2));
        std::error_code ec;
        fs::rename(tmp, cache_dir, ec);
        if (ec)
          fs::remove_all(tmp);  // another run cached it first
        else
          log->info("stage {}: outputs cached in {}", st.name, cache_dir.string());
      } catch (const std::exception& e) {
        std::error_code ec;
        fs::remove_all(tmp, ec);
        log->warn("stage {}: outputs not cached: {}", st.name, error_message(e));
      }
    }
    log->info("stage {}: done in {:.1f} s", st.name, wall);
  }
  // A kill between the last state.json and summary.json writes left summary.json behind.
  write_file_atomic(run_dir / "summary.json", summary_of_state().dump(2) + "\n");
  record->finish("completed");
  log->info("run complete: {}", run_dir.string());
  return run_dir;
}

fs::path run_experiment(const ExperimentSpec& spec, PluginRegistry& registry, const RunOptions& options) {
  // Every way out after the start updates run.json: a refused start (locked or edited run
  // directory) leaves the directory's record alone.
  std::unique_ptr<detail::RunRecord> record;
  try {
    return run_stages(spec, registry, options, record);
  } catch (const std::exception& e) {
    if (record && record->record()["outcome"] == "running") {
      try {
        record->finish(StageContext::stop_requested() ? "interrupted" : "failed", error_message(e));
      } catch (const std::exception&) {
        // the run's own error is the one to report
      }
    }
    throw;
  }
}

}  // namespace il
