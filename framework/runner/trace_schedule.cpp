#include "trace_schedule.h"

#include <cmath>
#include <limits>

#include "il/error.h"

namespace tool {

using nlohmann::json;

const TraceSchedule::Row* TraceSchedule::at(int64_t k) const {
  for (const auto& r : rows)
    if (r.first <= k && k <= r.last) return &r;
  return nullptr;
}

namespace {

// A step number: an integer (or an integral float, as Python's json may write) in [0, kMaxTraceSteps).
bool step_number(const json& v, int64_t& out) {
  if (v.is_number_unsigned()) {
    if (v.get<uint64_t>() >= static_cast<uint64_t>(kMaxTraceSteps)) return false;
    out = static_cast<int64_t>(v.get<uint64_t>());
    return true;
  }
  if (v.is_number_integer()) {
    const auto i = v.get<int64_t>();
    if (i < 0 || i >= kMaxTraceSteps) return false;
    out = i;
    return true;
  }
  if (v.is_number_float()) {
    const double d = v.get<double>();
    if (!(d >= 0 && d < static_cast<double>(kMaxTraceSteps)) || d != std::floor(d)) return false;
    out = static_cast<int64_t>(d);
    return true;
  }
  return false;
}

}  // namespace

TraceSchedule parse_trace_schedule(const std::string& text, std::size_t action_dim, const std::string& label,
                                   const std::string& action_space) {
  json sched = json::parse(text, nullptr, false);
  if (!sched.is_object() || !sched.contains("action_schedule") || !sched["action_schedule"].is_array())
    throw il::Error(label + ": expected a JSON object with an action_schedule array and num_steps");
  TraceSchedule s;
  s.rows_json = sched["action_schedule"];
  const std::string range = "[0, " + std::to_string(kMaxTraceSteps) + ")";
  for (const auto& r : s.rows_json) {
    auto bad = [&](const std::string& why) {
      return il::Error(label + ": action_schedule row " + r.dump() + ": " + why);
    };
    if (!r.is_array() || r.size() != 2 + action_dim)
      throw bad("must be [first_step, last_step_inclusive, " + std::to_string(action_dim) + " action value(s)] for " +
                action_space);
    TraceSchedule::Row row;
    if (!step_number(r[0], row.first) || !step_number(r[1], row.last))
      throw bad("the steps must be integers in " + range);
    if (row.last < row.first) throw bad("the last step is before the first");
    for (std::size_t i = 0; i < action_dim; ++i) {
      const json& v = r[2 + i];
      const double d = v.is_number() ? v.get<double>() : std::nan("");
      if (!std::isfinite(d) || std::fabs(d) > std::numeric_limits<float>::max())
        throw bad("action value " + v.dump() + " is not a float32 number");
      row.action.push_back(static_cast<float>(d));
    }
    s.rows.push_back(std::move(row));
  }
  if (sched.contains("num_steps")) {
    if (!step_number(sched["num_steps"], s.num_steps))
      throw il::Error(label + ": num_steps " + sched["num_steps"].dump() + " must be an integer in " + range);
  } else {
    for (const auto& r : s.rows) s.num_steps = std::max<int64_t>(s.num_steps, r.last + 1);
  }
  return s;
}

}  // namespace tool
