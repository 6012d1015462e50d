#include "run_state.h"

#include "il/error.h"
#include "il/files.h"
#include "il/spec.h"

namespace il::detail {

using json = nlohmann::json;

namespace {

json parse(const std::filesystem::path& file) {
  const std::string text = read_file(file);
  try {
    return json::parse(text);
  } catch (const json::exception& e) {
    throw Error(file.string() + ": not valid JSON: " + e.what());
  }
}

[[noreturn]] void bad(const std::filesystem::path& file, const std::string& key, const std::string& expected) {
  throw Error(file.string() + ": " + key + ": expected " + expected);
}

void check_mark(const std::filesystem::path& file, const std::string& key, const json& mark) {
  if (!mark.is_object() || !mark.contains("metrics.jsonl") || !mark["metrics.jsonl"].is_number_integer() ||
      mark["metrics.jsonl"].get<int64_t>() < 0)
    bad(file, key, "a metrics mark {\"metrics.jsonl\": bytes >= 0, \"sinks\": [...]}");
  if (mark.contains("sinks") && !mark["sinks"].is_array()) bad(file, key + ".sinks", "an array");
}

}  // namespace

json read_run_state(const std::filesystem::path& file) {
  json state = parse(file);
  if (!state.is_object()) bad(file, "the top level", "an object");
  if (!state.contains("stages") || !state["stages"].is_object()) bad(file, "stages", "an object");
  if (state.contains("spec_hash") && !state["spec_hash"].is_string()) bad(file, "spec_hash", "a string");
  for (auto it = state["stages"].begin(); it != state["stages"].end(); ++it) {
    const std::string key = "stages." + printable(it.key());
    const json& rec = *it;
    if (rec.is_null()) continue;  // a stage that never started
    if (!rec.is_object()) bad(file, key, "an object");
    if (!rec.contains("status") || !rec["status"].is_string()) bad(file, key + ".status", "a string");
    const std::string status = rec["status"].get<std::string>();
    if (status != "running" && status != "done" && status != "failed")
      bad(file, key + ".status", "\"running\", \"done\" or \"failed\"");
    if (rec.contains("plugin") && !rec["plugin"].is_string()) bad(file, key + ".plugin", "a string");
    if (rec.contains("summary") && !rec["summary"].is_object()) bad(file, key + ".summary", "an object");
    if (rec.contains("metrics_mark")) check_mark(file, key + ".metrics_mark", rec["metrics_mark"]);
    if (status == "done" && !rec.contains("outputs")) bad(file, key + ".outputs", "an object (the stage is done)");
    if (rec.contains("outputs")) {
      if (!rec["outputs"].is_object()) bad(file, key + ".outputs", "an object");
      for (auto o = rec["outputs"].begin(); o != rec["outputs"].end(); ++o)
        if (!o->is_string()) bad(file, key + ".outputs." + printable(o.key()), "a path inside the run directory");
    }
  }
  return state;
}

json read_checkpoint_journal(const std::filesystem::path& file) {
  json journal = parse(file);
  if (!journal.is_object() || !journal.contains("metrics") || !journal.contains("summary"))
    bad(file, "the top level", "{\"metrics\": {...}, \"summary\": {...}}");
  if (!journal["summary"].is_object()) bad(file, "summary", "an object");
  if (!journal["metrics"].is_null()) check_mark(file, "metrics", journal["metrics"]);
  return journal;
}

json read_cache_entry(const std::filesystem::path& entry_dir) {
  const auto file = entry_dir / "stage.json";
  json entry = parse(file);
  if (!entry.is_object()) bad(file, "the top level", "{\"outputs\": {...}, \"summary\": {...}}");
  if (!entry.contains("outputs") || !entry["outputs"].is_object()) bad(file, "outputs", "an object");
  if (!entry.contains("summary") || !entry["summary"].is_object()) bad(file, "summary", "an object");
  for (auto it = entry["outputs"].begin(); it != entry["outputs"].end(); ++it)
    if (!it->is_string() || !is_plain_name(it->get<std::string>()) || !entry_exists(entry_dir / it->get<std::string>()))
      bad(file, "outputs." + printable(it.key()), "the name of a file inside the entry");
  return entry;
}

}  // namespace il::detail
