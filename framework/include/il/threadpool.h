// A fixed pool of worker threads for data-parallel loops (vector envs, evaluation). Work is
// split by index, so results do not depend on the number of threads.
#pragma once
#include <condition_variable>
#include <cstdint>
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
  // exception thrown by fn is rethrown here.
  void parallel_for(int64_t n, const std::function<void(int64_t)>& fn);

 private:
  void worker();
  std::vector<std::thread> workers_;
  std::mutex mu_;
  std::condition_variable cv_, done_cv_;
  const std::function<void(int64_t)>* job_ = nullptr;
  int64_t n_ = 0, next_ = 0, finished_ = 0;
  uint64_t generation_ = 0;
  bool stop_ = false;
  std::exception_ptr error_;
};

int hardware_threads();

}  // namespace il
