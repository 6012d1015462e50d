// A fixed pool of worker threads for data-parallel loops (vector envs; rollouts step on the
// OpenMP team instead when the SDK is built with OpenMP, rollout.cpp says why). Work is
// split by index, so results do not depend on the number of threads. Hand-off is lock-free with
// a short spin before sleeping: a CarRacing state-only step is ~22 us, so a mutex/condvar
// round trip per step would cost as much as the work.
#pragma once
#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace il {

class ThreadPool {
 public:
  explicit ThreadPool(int threads);  // threads <= 1: run inline on the caller
  ~ThreadPool();
  int size() const { return static_cast<int>(workers_.size()) + 1; }
  // Calls fn(i) for i in [0, n), blocking until all are done; the caller takes part. The first
  // exception thrown by fn is rethrown here. Not reentrant.
  void parallel_for(int64_t n, const std::function<void(int64_t)>& fn);

 private:
  void worker();
  void run_items();
  std::vector<std::thread> workers_;
  std::atomic<const std::function<void(int64_t)>*> job_{nullptr};
  std::atomic<int64_t> n_{0}, next_{0}, done_{0};
  std::atomic<uint64_t> generation_{0};
  std::atomic<bool> stop_{false};
  std::mutex mu_;  // sleeping workers and the first error
  std::condition_variable cv_;
  std::exception_ptr error_;
};

int hardware_threads();

// The threads of the stage being run (a run's `threads`; `runner evaluate --threads`), for
// libraries with a pool of their own: a torch policy (il::nn) created in a stage that did not set
// libtorch's thread count itself runs with these. Results depend on libtorch's thread count in
// their last bits, so this keeps an evaluation's numbers the same whichever stages ran before it
// in the process (a resumed run, `runner run --only`, `runner evaluate`). StageContext's
// constructor begins a scope per stage; compute_scope() tells the scopes apart (0: none yet, when
// compute_threads() is 1).
void begin_compute_scope(int threads);
int compute_threads();
uint64_t compute_scope();

}  // namespace il
