// The small dataset the dataset tests write and read back (test_dataset.cpp, test_dataset_minari.cpp):
// a pixels part with recognisable bytes and a state part with infinite bounds (like car_racing's,
// which must survive the space JSON), three actions, two episodes recorded interleaved.
#pragma once
#include <cmath>
#include <filesystem>

#include "il/dataset.h"

namespace il::test {

inline il::ObservationSpace sample_space() {
  il::ObservationSpace s;
  s.parts.push_back({"pixels", il::Box{{4, 5, 3}, il::DType::UInt8, {0}, {255}}});
  s.parts.push_back({"state", il::Box{{2}, il::DType::Float32, {-INFINITY}, {INFINITY}}});
  return s;
}

inline il::ActionSpace sample_actions() {
  il::ActionSpace a;
  a.box = il::Box{{3}, il::DType::Float32, {-1}, {1}};
  return a;
}

// Two episodes (lengths 3 and 5, seeds 11 and 12) recorded interleaved. Episode 0 earns 1 per
// step; episode 1 earns 0.5 per step, or 0.5 * t with `growing_reward`. With `taken`, the executed
// action is the label plus 0.5 in its first element (DAgger: someone else drove).
inline void write_sample_dataset(const std::filesystem::path& path, const il::DatasetMeta& meta, bool taken = false,
                                 bool growing_reward = false) {
  il::ObservationBatch obs(sample_space(), 1);
  il::Observation o = obs.at(0);
  auto fill = [&](int ep, int t) {
    for (int k = 0; k < 60; ++k) o.bytes(0)[k] = static_cast<uint8_t>(ep * 50 + t + k);
    auto s = o.part<float>(1);
    s[0] = static_cast<float>(ep), s[1] = static_cast<float>(t);
  };
  il::DatasetWriter w(path, sample_space(), sample_actions(), meta, {}, taken);
  int a = w.begin_episode(11), b = w.begin_episode(12);
  for (int t = 0; t < 5; ++t) {
    float la[3] = {0.1f * t, 0, 1}, lb[3] = {-0.1f * t, 1, 0};
    float ta[3] = {la[0] + 0.5f, 0, 1}, tb[3] = {lb[0] + 0.5f, 1, 0};
    if (t < 3) {
      fill(0, t);
      w.add_step(a, o, la, 1.0, t == 2, false, ta);
    }
    if (t == 3) {
      fill(0, 3);
      w.end_episode(a, o);
    }
    fill(1, t);
    w.add_step(b, o, lb, growing_reward ? 0.5 * t : 0.5, false, t == 4, tb);
  }
  fill(1, 5);
  w.end_episode(b, o);
  w.commit();
}

}  // namespace il::test
