// fuzz_trace_schedule: the action schedule of `runner trace` (framework/runner/trace_schedule.h).
// The first byte chooses the action dimension (0-4), the rest is the schedule's JSON.
// Expected outcomes: a schedule or il::Error; a parsed schedule has rows of that dimension,
// steps within their bounds and finite actions.
#include <cmath>
#include <cstdint>

#include "fuzz_support.h"
#include "trace_schedule.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  const std::size_t dim = data[0] % 5;
  const std::string text(reinterpret_cast<const char*>(data) + 1, size - 1);
  tool::TraceSchedule s;
  try {
    s = tool::parse_trace_schedule(text, dim, "schedule.json", "Box(-1, 1, (" + std::to_string(dim) + ",), float32)");
  } catch (const il::Error&) {
    return 0;
  }
  if (s.num_steps < 0 || s.num_steps > tool::kMaxTraceSteps) il_fuzz::fail("num_steps out of bounds");
  if (s.rows.size() != s.rows_json.size()) il_fuzz::fail("rows lost");
  for (const auto& r : s.rows) {
    if (r.first < 0 || r.last < r.first || r.last >= tool::kMaxTraceSteps) il_fuzz::fail("row steps out of bounds");
    if (r.action.size() != dim) il_fuzz::fail("row of the wrong dimension");
    for (float a : r.action)
      if (!std::isfinite(a)) il_fuzz::fail("non-finite action");
  }
  // What the trace loop asks for, over the first steps (and the rows' own ends).
  for (int64_t k = 0; k < std::min<int64_t>(s.num_steps, 64); ++k) (void)s.at(k);
  for (const auto& r : s.rows)
    if (s.at(r.first) == nullptr || s.at(r.last) == nullptr) il_fuzz::fail("a row does not cover its own steps");
  return 0;
}
