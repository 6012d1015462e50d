// Summary statistics used by evaluators and reports.
#pragma once
#include <vector>

namespace il {

struct Summary {
  int n = 0;
  double mean = 0, std = 0;            // std: population (ddof 0), as numpy and SB3's evaluate_policy report
  double ci95_low = 0, ci95_high = 0;  // Student-t interval for the mean (sample std, n-1 dof)
  double min = 0, max = 0;
};
Summary summarize(const std::vector<double>& x);
// mean(a) - mean(b) with Welch's 95 % interval (unequal variances, Welch-Satterthwaite degrees
// of freedom rounded down). Needs two or more values on each side; otherwise lo = hi = diff.
struct Difference {
  double diff = 0, lo = 0, hi = 0;
  double dof = 0;
};
Difference welch_difference(const std::vector<double>& a, const std::vector<double>& b);
// Two-sided Student-t quantile: t such that P(|T_dof| <= t) = level.
double student_t_quantile(double level, int dof);

}  // namespace il
