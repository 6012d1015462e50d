// fuzz_run_files: the readers of files read back from a run directory. The input holds up to
// eight parts separated by lines "%%": metrics.jsonl, summary.json, state.json, spec.yaml,
// eval/eval.json (a stage "eval"'s evaluation record), a checkpoint's journal.json, a stage-cache
// entry's stage.json and a TensorBoard event file; the files of the parts present are written into
// a fresh run directory, which is read by il::read_metrics (metrics.jsonl), the report's
// il::report::load_run (framework/report/run_data.cpp), the runner's resume readers
// (framework/host/src/run_state.h) and, last, `resume --only eval`'s rewrite of the logs
// (il::detail::drop_stage_records). Expected outcomes: the data, or il::Error.
#include <cstdint>

#include "fuzz_support.h"
#include "il/metrics.h"
#include "il/report/run_data.h"
#include "log_sinks.h"
#include "run_state.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view in(reinterpret_cast<const char*>(data), size);
  auto parts = il_fuzz::split_parts(in, 8);
  static const char* names[] = {"metrics.jsonl",
                                "summary.json",
                                "state.json",
                                "spec.yaml",
                                "eval/eval.json",
                                "ckpt/journal.json",
                                "cache/entry/stage.json",
                                "tensorboard/events.out.tfevents.1.host"};
  const auto dir = il_fuzz::fresh_scratch() / "run";
  il_fuzz::fs::create_directories(dir);
  for (std::size_t i = 0; i < parts.size(); ++i) il_fuzz::write(dir / names[i], parts[i]);

  try {
    auto records = il::read_metrics(dir / "metrics.jsonl");
    (void)records;
  } catch (const il::Error&) {}
  try {
    auto run = il::report::load_run(dir);
    // A role is what the spec's compare: declares for the stage, or "" when it declares none.
    for (const auto& e : run.evals) {
      if (e.label.empty()) il_fuzz::fail("an evaluation without a label");
      if (!e.role.empty() && (!run.roles.count(e.stage) || run.roles.at(e.stage) != e.role))
        il_fuzz::fail("an evaluation with a role the spec does not declare for its stage");
    }
  } catch (const il::Error&) {}
  try {
    auto state = il::detail::read_run_state(dir / "state.json");
    // What run.cpp relies on once the reader has accepted the file.
    for (const auto& [name, rec] : state["stages"].items())
      if (!rec.is_null() && !rec["status"].is_string()) il_fuzz::fail("a stage record without a status string");
  } catch (const il::Error&) {}
  try {
    (void)il::detail::read_checkpoint_journal(dir / "ckpt" / "journal.json");
  } catch (const il::Error&) {}
  try {
    auto entry = il::detail::read_cache_entry(dir / "cache" / "entry");
    for (const auto& [key, name] : entry["outputs"].items())
      if (name.get<std::string>().find('/') != std::string::npos) il_fuzz::fail("a cache output outside its entry");
  } catch (const il::Error&) {}
  try {
    il::detail::drop_stage_records(dir, "eval");
    // What a resumed stage relies on: none of its old records is left.
    for (const auto& r : il::read_metrics(dir / "metrics.jsonl"))
      if (r.stage == "eval") il_fuzz::fail("a record of the dropped stage is left");
  } catch (const il::Error&) {}
  return 0;
}
