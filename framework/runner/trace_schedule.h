// The action schedule of `runner trace` (cmd_trace.cpp): JSON with "action_schedule":
// [[first_step, last_step_inclusive, a0, a1, ...], ...] and optionally "num_steps" (default: one
// past the last row's last step); a reference trajectory.json is a valid schedule. Parsed on its
// own so that the fuzzer (tests/fuzz/fuzz_trace_schedule.cpp) reaches it without an env.
#pragma once
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace tool {

struct TraceSchedule {
  struct Row {
    int64_t first = 0, last = 0;  // inclusive step range
    std::vector<float> action;
  };
  std::vector<Row> rows;
  int64_t num_steps = 0;
  nlohmann::json rows_json;  // the rows as given (written back into trajectory.json)
  // The first row covering step k, or nullptr.
  const Row* at(int64_t k) const;
};

// The most steps a schedule may ask for (and the largest step a row may name).
inline constexpr int64_t kMaxTraceSteps = 100'000'000;

// Parses and checks a schedule for actions of `action_dim` values; throws il::Error naming
// `label` (the file) and the row on anything malformed: not JSON, rows of the wrong length, step
// numbers that are not integers in [0, kMaxTraceSteps), last < first, non-numeric or
// out-of-float-range action values, a negative or too large num_steps. `action_space` (its str())
// is only used in messages.
TraceSchedule parse_trace_schedule(const std::string& text, std::size_t action_dim, const std::string& label,
                                   const std::string& action_space);

}  // namespace tool
