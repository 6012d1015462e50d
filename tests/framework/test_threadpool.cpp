// The thread pool: every index runs once per call; a task's exception reaches the caller.
#include <gtest/gtest.h>

#include <stdexcept>
#include <vector>

#include "il/threadpool.h"

namespace {

// A parallel_for whose task 5 throws.
void throw_at_index_5(il::ThreadPool& pool) {
  pool.parallel_for(10, [](int64_t i) {
    if (i == 5) throw std::runtime_error("x");
  });
}

}  // namespace

TEST(ThreadPool, RunsEveryIndexOncePerCall) {
  il::ThreadPool pool(3);
  std::vector<int> hits(1000);
  for (int rep = 0; rep < 20; ++rep) pool.parallel_for(1000, [&](int64_t i) { hits[i]++; });
  for (int h : hits) EXPECT_EQ(h, 20);
}

// Many short calls of changing sizes (the vector env's case: a call per step): the caller takes
// indices from the front and the workers from the back, and no call leaks into the next.
TEST(ThreadPool, ManyShortCallsOfChangingSizesRunEveryIndexOnce) {
  for (int threads : {2, 3}) {
    il::ThreadPool pool(threads);
    std::vector<int> hits(16);
    std::vector<int> want(16);
    for (int rep = 0; rep < 20000; ++rep) {
      const int n = 2 + rep % 14;
      pool.parallel_for(n, [&](int64_t i) { hits[static_cast<std::size_t>(i)]++; });
      for (int i = 0; i < n; ++i) want[static_cast<std::size_t>(i)]++;
    }
    EXPECT_EQ(hits, want) << threads << " threads";
  }
}

TEST(ThreadPool, ParallelForRethrowsATaskException) {
  il::ThreadPool pool(3);
  EXPECT_THROW(throw_at_index_5(pool), std::runtime_error);
}

TEST(ThreadPool, StaysUsableAfterATaskThrew) {
  il::ThreadPool pool(3);
  std::vector<int> hits(1000);
  try {
    throw_at_index_5(pool);
  } catch (const std::runtime_error&) {}
  pool.parallel_for(4, [&](int64_t i) { hits[i] = -1; });
  EXPECT_EQ(hits[3], -1);
}
