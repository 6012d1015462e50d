#include <gtest/gtest.h>

#include <cmath>

#include "il/stats.h"
#include "il/threadpool.h"

TEST(Stats, StudentTQuantilesMatchTables) {
  EXPECT_NEAR(il::student_t_quantile(0.95, 1), 12.706, 1e-3);
  EXPECT_NEAR(il::student_t_quantile(0.95, 4), 2.776, 1e-3);
  EXPECT_NEAR(il::student_t_quantile(0.95, 10), 2.228, 1e-3);
  EXPECT_NEAR(il::student_t_quantile(0.95, 49), 2.0096, 1e-3);
}

TEST(Stats, SummaryMeanStdAndInterval) {
  auto s = il::summarize({1, 2, 3, 4, 5});
  EXPECT_DOUBLE_EQ(s.mean, 3);
  EXPECT_NEAR(s.std, std::sqrt(2.0), 1e-12);  // population std, like numpy / SB3
  double half = 2.776445 * std::sqrt(2.5) / std::sqrt(5.0);
  EXPECT_NEAR(s.ci95_low, 3 - half, 1e-4);
  EXPECT_NEAR(s.ci95_high, 3 + half, 1e-4);
  auto one = il::summarize({7});
  EXPECT_EQ(one.ci95_low, 7);
}

TEST(ThreadPool, RunsEveryIndexOnceAndPropagatesErrors) {
  il::ThreadPool pool(3);
  std::vector<int> hits(1000);
  for (int rep = 0; rep < 20; ++rep) pool.parallel_for(1000, [&](int64_t i) { hits[i]++; });
  for (int h : hits) EXPECT_EQ(h, 20);
  EXPECT_THROW(pool.parallel_for(10, [](int64_t i) { if (i == 5) throw std::runtime_error("x"); }), std::runtime_error);
  pool.parallel_for(4, [&](int64_t i) { hits[i] = -1; });
  EXPECT_EQ(hits[3], -1);
}
