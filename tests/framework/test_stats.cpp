// Statistics: Student t quantiles, summaries with their confidence interval, Welch differences.
#include <gtest/gtest.h>

#include <cmath>

#include "il/stats.h"

TEST(Stats, StudentTQuantilesMatchTables) {
  EXPECT_NEAR(il::student_t_quantile(0.95, 1), 12.706, 1e-3);
  EXPECT_NEAR(il::student_t_quantile(0.95, 4), 2.776, 1e-3);
  EXPECT_NEAR(il::student_t_quantile(0.95, 10), 2.228, 1e-3);
  EXPECT_NEAR(il::student_t_quantile(0.95, 49), 2.0096, 1e-3);
}

TEST(Stats, SummaryHasTheMeanThePopulationStdAndTheStudentTInterval) {
  auto s = il::summarize({1, 2, 3, 4, 5});
  EXPECT_DOUBLE_EQ(s.mean, 3);
  EXPECT_NEAR(s.std, std::sqrt(2.0), 1e-12);  // population std, like numpy / SB3
  double half = 2.776445 * std::sqrt(2.5) / std::sqrt(5.0);
  EXPECT_NEAR(s.ci95_low, 3 - half, 1e-4);
  EXPECT_NEAR(s.ci95_high, 3 + half, 1e-4);
}

TEST(Stats, SummaryOfOneValueHasTheValueAsItsLowerBound) {
  auto one = il::summarize({7});
  EXPECT_EQ(one.ci95_low, 7);
}

// Wikipedia's Welch's t-test example 1: t = -2.46, dof = 24.99; t(0.975, 24) = 2.0639.
TEST(Stats, WelchDifferenceMatchesTheTextbookExample) {
  const std::vector<double> a = {27.5, 21.0, 19.0, 23.6, 17.0, 17.9, 16.9, 20.1,
                                 21.9, 22.6, 23.1, 19.6, 19.0, 21.7, 21.4};
  const std::vector<double> b = {27.1, 22.0, 20.8, 23.4, 23.4, 23.5, 25.8, 22.0,
                                 24.8, 20.2, 21.9, 22.1, 22.9, 20.5, 24.4};
  const il::Difference d = il::welch_difference(a, b);
  EXPECT_NEAR(d.diff, -2.16667, 1e-4);
  EXPECT_NEAR(d.dof, 24.9885, 1e-3);
  EXPECT_NEAR(d.lo, -2.16667 - 2.0639 * 0.882425, 1e-3);
  EXPECT_NEAR(d.hi, -2.16667 + 2.0639 * 0.882425, 1e-3);
}

TEST(Stats, WelchDifferenceWithASingleValueSampleHasAZeroWidthInterval) {
  const il::Difference one = il::welch_difference({5.0}, {1.0, 2.0});
  EXPECT_DOUBLE_EQ(one.lo, 3.5);
  EXPECT_DOUBLE_EQ(one.hi, 3.5);
}
