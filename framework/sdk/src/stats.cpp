#include "il/stats.h"

#include <algorithm>
#include <cmath>

namespace il {

// Regularised incomplete beta I_x(a, b) by Lentz's continued fraction (Numerical Recipes 6.4).
static double betacf(double a, double b, double x) {
  const double eps = 1e-14, fpmin = 1e-300;
  double qab = a + b, qap = a + 1, qam = a - 1, c = 1, d = 1 - qab * x / qap;
  if (std::fabs(d) < fpmin) d = fpmin;
  d = 1 / d;
  double h = d;
  for (int m = 1; m <= 300; ++m) {
    int m2 = 2 * m;
    double aa = m * (b - m) * x / ((qam + m2) * (a + m2));
    d = 1 + aa * d;
    if (std::fabs(d) < fpmin) d = fpmin;
    c = 1 + aa / c;
    if (std::fabs(c) < fpmin) c = fpmin;
    d = 1 / d;
    h *= d * c;
    aa = -(a + m) * (qab + m) * x / ((a + m2) * (qap + m2));
    d = 1 + aa * d;
    if (std::fabs(d) < fpmin) d = fpmin;
    c = 1 + aa / c;
    if (std::fabs(c) < fpmin) c = fpmin;
    d = 1 / d;
    double del = d * c;
    h *= del;
    if (std::fabs(del - 1) < eps) break;
  }
  return h;
}

static double ibeta(double a, double b, double x) {
  if (x <= 0) return 0;
  if (x >= 1) return 1;
  double bt = std::exp(std::lgamma(a + b) - std::lgamma(a) - std::lgamma(b) + a * std::log(x) + b * std::log(1 - x));
  if (x < (a + 1) / (a + b + 2)) return bt * betacf(a, b, x) / a;
  return 1 - bt * betacf(b, a, 1 - x) / b;
}

// P(|T| <= t) for Student's t with dof degrees of freedom.
static double t_two_sided(double t, int dof) {
  double x = dof / (dof + t * t);
  return 1 - ibeta(dof / 2.0, 0.5, x);
}

double student_t_quantile(double level, int dof) {
  if (dof < 1) return std::nan("");
  double lo = 0, hi = 1e3;
  for (int i = 0; i < 200; ++i) {
    double mid = 0.5 * (lo + hi);
    (t_two_sided(mid, dof) < level ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

Summary summarize(const std::vector<double>& x) {
  Summary s;
  s.n = static_cast<int>(x.size());
  if (x.empty()) return s;
  double sum = 0;
  for (double v : x) sum += v;
  s.mean = sum / s.n;
  double ss = 0;
  for (double v : x) ss += (v - s.mean) * (v - s.mean);
  s.std = std::sqrt(ss / s.n);
  s.min = *std::min_element(x.begin(), x.end());
  s.max = *std::max_element(x.begin(), x.end());
  if (s.n > 1) {
    double half = student_t_quantile(0.95, s.n - 1) * std::sqrt(ss / (s.n - 1)) / std::sqrt(static_cast<double>(s.n));
    s.ci95_low = s.mean - half;
    s.ci95_high = s.mean + half;
  } else {
    s.ci95_low = s.ci95_high = s.mean;
  }
  return s;
}

Difference welch_difference(const std::vector<double>& a, const std::vector<double>& b) {
  Difference d;
  if (a.empty() || b.empty()) return d;
  const Summary sa = summarize(a), sb = summarize(b);
  d.diff = d.lo = d.hi = sa.mean - sb.mean;
  if (sa.n < 2 || sb.n < 2) return d;
  // Sample variances of the means (n - 1 in the variance).
  const double va = sa.std * sa.std / (sa.n - 1), vb = sb.std * sb.std / (sb.n - 1);
  const double se2 = va + vb;
  if (!(se2 > 0)) return d;
  d.dof = se2 * se2 / (va * va / (sa.n - 1) + vb * vb / (sb.n - 1));
  const double half = student_t_quantile(0.95, std::max(1, static_cast<int>(d.dof))) * std::sqrt(se2);
  d.lo = d.diff - half;
  d.hi = d.diff + half;
  return d;
}

}  // namespace il
