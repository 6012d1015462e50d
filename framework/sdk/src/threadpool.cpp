#include "il/threadpool.h"

#include "claim.h"

#include <algorithm>
#include <chrono>

namespace il {

namespace {
inline void cpu_relax() {
#if defined(__x86_64__) || defined(__i386__)
  __builtin_ia32_pause();
#endif
}
constexpr auto kSpin = std::chrono::microseconds(50);
std::atomic<int> g_compute_threads{1};

// The pool a thread works for and its place there (workers 1.., the caller 0): a call's indices
// are claimed from both ends (claim.h), the caller's from the front, the workers' from the back
// (measured, 2 CarRacing copies on 2 threads, pixels: 6,258 steps/s with any thread taking any
// index, 6,943 with each copy kept on one).
struct Seat {
  const void* pool = nullptr;
  int index = 0;
};
thread_local Seat t_seat;
std::atomic<uint64_t> g_compute_scope{0};
}  // namespace

void begin_compute_scope(int threads) {
  g_compute_threads.store(std::max(1, threads));
  g_compute_scope.fetch_add(1);
}
int compute_threads() { return g_compute_threads.load(); }
uint64_t compute_scope() { return g_compute_scope.load(); }

int hardware_threads() {
  unsigned n = std::thread::hardware_concurrency();
  return n == 0 ? 1 : static_cast<int>(n);
}

ThreadPool::ThreadPool(int threads) {
  for (int i = 1; i < threads; ++i)
    workers_.emplace_back([this, i] {
      t_seat = {this, i};
      worker();
    });
}

ThreadPool::~ThreadPool() {
  stop_.store(true);
  { std::lock_guard<std::mutex> lock(mu_); }
  cv_.notify_all();
  for (auto& t : workers_) t.join();
}

void ThreadPool::run_items() {
  const bool front = !(t_seat.pool == this && t_seat.index > 0);
  const uint64_t generation = generation_.load(std::memory_order_acquire);
  for (;;) {
    const int64_t i = detail::claim_index(next_, generation, n_, front);
    if (i < 0) return;
    const auto* job = job_.load(std::memory_order_acquire);
    try {
      (*job)(i);
    } catch (...) {
      std::lock_guard<std::mutex> g(mu_);
      if (!error_) error_ = std::current_exception();
    }
    done_.fetch_add(1, std::memory_order_acq_rel);
  }
}

void ThreadPool::worker() {
  uint64_t seen = 0;
  for (;;) {
    auto until = std::chrono::steady_clock::now() + kSpin;
    while (generation_.load(std::memory_order_acquire) == seen && !stop_.load()) {
      cpu_relax();
      if (std::chrono::steady_clock::now() > until) {
        std::unique_lock<std::mutex> lock(mu_);
        cv_.wait(lock, [&] { return generation_.load() != seen || stop_.load(); });
      }
    }
    if (stop_.load()) return;
    seen = generation_.load(std::memory_order_acquire);
    run_items();
  }
}

void ThreadPool::parallel_for(int64_t n, const std::function<void(int64_t)>& fn) {
  if (n <= 0) return;
  if (workers_.empty() || n == 1) {
    for (int64_t i = 0; i < n; ++i) fn(i);
    return;
  }
  if (n > detail::kClaimMax) {  // more than the claim counter holds: in parts
    for (int64_t a = 0; a < n; a += detail::kClaimMax)
      parallel_for(std::min(detail::kClaimMax, n - a), [&](int64_t i) { fn(a + i); });
    return;
  }
  // Order: the job, then the counter with this call's generation, then n (a worker that sees the
  // new counter before n sees no item to take), then the generation that wakes the workers.
  const uint64_t generation = generation_.load(std::memory_order_relaxed) + 1;  // only callers write it
  job_.store(&fn, std::memory_order_release);
  done_.store(0, std::memory_order_release);
  next_.store(detail::claim_start(generation), std::memory_order_release);
  n_.store(n, std::memory_order_release);
  generation_.store(generation, std::memory_order_release);
  {
    std::lock_guard<std::mutex> lock(mu_);  // no lost wake-up between a worker's check and wait
  }
  cv_.notify_all();
  run_items();
  while (done_.load(std::memory_order_acquire) < n) cpu_relax();
  n_.store(0, std::memory_order_release);
  std::exception_ptr err;
  {
    std::lock_guard<std::mutex> g(mu_);
    err = error_;
    error_ = nullptr;
  }
  if (err) std::rethrow_exception(err);
}

}  // namespace il
