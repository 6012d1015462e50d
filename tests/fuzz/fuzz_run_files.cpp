// fuzz_run_files: the readers of files read back from a run directory. The input holds up to
// five parts separated by lines "%%": metrics.jsonl, summary.json, state.json, spec.yaml and
// eval/eval.json (a stage "eval"'s evaluation record); the files of the parts present are written
// into a fresh run directory, which is read by il::read_metrics (metrics.jsonl) and by the
// report's il::report::load_run (everything; framework/report/run_data.cpp).
// Expected outcomes: the data, or il::Error.
// Not reached: the runner's own reading of state.json (resume) and of stage-cache stage.json
// files, which is inline in run_experiment (framework/src/run.cpp).
#include <cstdint>

#include "fuzz_support.h"
#include "il/metrics.h"
#include "report_data.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view in(reinterpret_cast<const char*>(data), size);
  auto parts = il_fuzz::split_parts(in, 5);
  static const char* names[] = {"metrics.jsonl", "summary.json", "state.json", "spec.yaml", "eval/eval.json"};
  const auto dir = il_fuzz::fresh_scratch() / "run";
  il_fuzz::fs::create_directories(dir);
  for (std::size_t i = 0; i < parts.size(); ++i) il_fuzz::write(dir / names[i], parts[i]);

  try {
    auto records = il::read_metrics(dir / "metrics.jsonl");
    (void)records;
  } catch (const il::Error&) {}
  try {
    auto run = il::report::load_run(dir);
    for (const auto& e : run.evals)
      if (e.role.empty() || e.label.empty()) il_fuzz::fail("an evaluation without a role or label");
  } catch (const il::Error&) {}
  return 0;
}
