// Helpers shared by the simulation tests: reading the Gymnasium recordings.
#pragma once
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "il_test/support.h"

namespace car_racing::test {

inline std::string ref_dir(int seed) {
  return (il::test::data_dir() / "car_racing_v3" / ("seed_" + std::to_string(seed))).string();
}

inline nlohmann::json load_json(const std::string& path) {
  std::ifstream f(path);
  if (!f) throw std::runtime_error("cannot open " + path);
  return nlohmann::json::parse(f);
}

}  // namespace car_racing::test
