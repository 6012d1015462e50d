// Indices of a parallel loop claimed from both ends of [0, n): one thread (the caller) takes them
// from the front, the others from the back, so from call to call an index (a vector env's copy)
// tends to stay on one thread and its state in that core's caches, while the split point still
// follows the work. Used by il::ThreadPool and by the rollouts' OpenMP stepping. Internal.
//
// One 64-bit word: the front count (bits 0-19), the back count (20-39) and a tag (40-63), so that a
// thread still on an earlier call of a reused word claims nothing of a later one (unless it stalled
// between reading the word and taking from it for 2^24 calls).
#pragma once
#include <atomic>
#include <cstdint>

namespace il::detail {

constexpr int kClaimBits = 20;
constexpr int64_t kClaimMax = (int64_t(1) << kClaimBits) - 1;  // indices a call can hold

// The word that starts a call with this tag (the low 24 bits count).
inline int64_t claim_start(uint64_t tag) { return static_cast<int64_t>(tag << (2 * kClaimBits)); }

// The next index, or -1 when none is left or the word is another call's. `n` is read after the
// word's tag matched (a caller stores the word first, then n).
inline int64_t claim_index(std::atomic<int64_t>& word, uint64_t tag, const std::atomic<int64_t>& n, bool front) {
  constexpr uint64_t kCount = (uint64_t(1) << kClaimBits) - 1;
  int64_t cur = word.load(std::memory_order_acquire);
  for (;;) {
    const auto u = static_cast<uint64_t>(cur);
    if ((u >> (2 * kClaimBits)) != (tag & ((uint64_t(1) << (64 - 2 * kClaimBits)) - 1))) return -1;
    const int64_t total = n.load(std::memory_order_acquire), f = static_cast<int64_t>(u & kCount),
                  b = static_cast<int64_t>(u >> kClaimBits & kCount);
    if (f + b >= total) return -1;
    const auto taken = static_cast<int64_t>(front ? u + 1 : u + (uint64_t(1) << kClaimBits));
    if (word.compare_exchange_weak(cur, taken, std::memory_order_acq_rel, std::memory_order_acquire))
      return front ? f : total - 1 - b;
  }
}

}  // namespace il::detail
