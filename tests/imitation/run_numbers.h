// What two runs of one spec and seed must share: the metrics.jsonl records and summary.json,
// without clocks and rates and with the run's own directory in paths replaced by "<run>".
#pragma once
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "il/files.h"
#include "il_test/support.h"

namespace il::test {

// Keys whose values are clocks or rates: the only numbers allowed to differ between two runs.
inline bool is_timing_key(const std::string& k) {
  for (const char* t : {"time", "per_s", "fps", "seconds", "elapsed", "started", "finished"})
    if (k.find(t) != std::string::npos) return true;
  return false;
}

inline nlohmann::json without_timing(const nlohmann::json& j, const std::string& run_dir) {
  if (j.is_object()) {
    nlohmann::json o = nlohmann::json::object();
    for (const auto& [k, v] : j.items())
      if (!is_timing_key(k)) o[k] = without_timing(v, run_dir);
    return o;
  }
  if (j.is_array()) {
    nlohmann::json a = nlohmann::json::array();
    for (const auto& v : j) a.push_back(without_timing(v, run_dir));
    return a;
  }
  if (j.is_string()) {
    std::string t = j.get<std::string>();
    for (auto p = t.find(run_dir); p != std::string::npos; p = t.find(run_dir)) t.replace(p, run_dir.size(), "<run>");
    return t;
  }
  return j;
}

struct RunNumbers {
  std::vector<nlohmann::json> metrics;  // each record without its timing keys
  nlohmann::json summary;               // summary.json without timing keys
};

inline RunNumbers read_numbers(const std::filesystem::path& run) {
  RunNumbers n;
  std::istringstream lines(il::read_file(run / "metrics.jsonl"));
  for (std::string line; std::getline(lines, line);)
    if (!line.empty()) n.metrics.push_back(without_timing(nlohmann::json::parse(line), run.string()));
  n.summary = without_timing(nlohmann::json::parse(il::read_file(run / "summary.json")), run.string());
  return n;
}

// Writes `spec` to d/spec.yaml, runs it into d/<name> and reads its numbers.
inline RunNumbers run_spec(const TempDir& d, const std::string& spec, const std::string& name,
                           const std::string& overrides = "") {
  write_text(d / "spec.yaml", spec);
  const std::filesystem::path run = d / name;
  auto r =
      run_runner(shell_quote((d / "spec.yaml").string()) + " --run-dir " + shell_quote(run.string()) + " " + overrides);
  EXPECT_EQ(r.status, 0) << r.output;
  return read_numbers(run);
}

inline void expect_identical(const RunNumbers& a, const RunNumbers& b) {
  ASSERT_EQ(a.metrics.size(), b.metrics.size());
  for (std::size_t i = 0; i < a.metrics.size(); ++i) ASSERT_EQ(a.metrics[i], b.metrics[i]) << "metrics record " << i;
  EXPECT_EQ(a.summary, b.summary);
}

}  // namespace il::test
