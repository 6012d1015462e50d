// Progress of a long stage: a bar with rate and ETA on a terminal, plain periodic log lines
// when stderr is not a terminal (CI, files).
#pragma once
#include <chrono>
#include <cstdint>
#include <string>

namespace il {

class Progress {
 public:
  Progress(std::string label, int64_t total, std::string unit = "steps");
  ~Progress();
  void update(int64_t done);  // absolute count
  void add(int64_t n) { update(done_ + n); }
  void finish();
  static void set_quiet(bool q);  // tests

 private:
  void draw(bool final);
  std::string label_, unit_;
  int64_t total_, done_ = 0;
  bool tty_, finished_ = false;
  std::chrono::steady_clock::time_point start_, last_;
};

}  // namespace il
