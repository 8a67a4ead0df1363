// Replicate statistics: the mean and the sample standard deviation by the Bessel formula
// (n - 1 in the denominator), as the paper uses over its five replicates. Pure.
#pragma once

#include <cmath>
#include <vector>

namespace conelab {

inline double Mean(const std::vector<double>& x) {
  if (x.empty()) return 0.0;
  double sum = 0.0;
  for (const double v : x) sum += v;
  return sum / static_cast<double>(x.size());
}

// 0 for fewer than two values.
inline double SampleStd(const std::vector<double>& x) {
  if (x.size() < 2) return 0.0;
  const double m = Mean(x);
  double ss = 0.0;
  for (const double v : x) ss += (v - m) * (v - m);
  return std::sqrt(ss / static_cast<double>(x.size() - 1));
}

// The overlapping Allan variance (IEEE Std 952) of the n samples x at clusters of m samples:
// half the mean square difference of adjacent cluster means. 0 when 2m > n.
inline double OverlappingAllanVariance(const double* x, size_t n, size_t m) {
  if (m == 0 || 2 * m > n) return 0.0;
  std::vector<double> prefix(n + 1, 0.0);
  for (size_t i = 0; i < n; ++i) prefix[i + 1] = prefix[i] + x[i];
  const double width = static_cast<double>(m);
  double sum = 0.0;
  const size_t terms = n - 2 * m + 1;
  for (size_t i = 0; i < terms; ++i) {
    const double a = (prefix[i + m] - prefix[i]) / width;
    const double b = (prefix[i + 2 * m] - prefix[i + m]) / width;
    sum += (b - a) * (b - a);
  }
  return sum / (2.0 * static_cast<double>(terms));
}

// The coverage factor of an expanded uncertainty at about 95 % (95.45 %: k = 2 for infinite
// degrees of freedom) for `dof` effective degrees of freedom: Student's t (JCGM 100, table G.2).
// A fractional dof is rounded down (the table's rule); infinite or > 1e6 gives 2.
inline double CoverageFactor95(double dof) {
  // Rows 1..20, then 25, 30, 35, 40, 45, 50, 100 (JCGM 100 table G.2, p = 95.45 %).
  static constexpr double kTable[] = {13.97, 4.53, 3.31, 2.87, 2.65, 2.52, 2.43, 2.37, 2.32, 2.28,
                                      2.25,  2.23, 2.21, 2.20, 2.18, 2.17, 2.16, 2.15, 2.14, 2.13};
  static constexpr double kNu[] = {20, 25, 30, 35, 40, 45, 50, 100};
  static constexpr double kK[] = {2.13, 2.11, 2.09, 2.07, 2.06, 2.06, 2.05, 2.025};
  if (!(dof >= 1.0 - 1e-9)) return kTable[0];
  if (!(dof <= 1e6)) return 2.0;
  // Rounded down (the table's rule), after a tolerance for rounding: 6.999999999999999 is 7.
  const double nu = std::floor(dof + 1e-9);
  if (nu <= 20.0) return kTable[static_cast<int>(nu) - 1];
  // Between rows: linear in 1/nu; beyond 100, towards (infinity, 2).
  for (int i = 1; i < 8; ++i) {
    if (nu <= kNu[i]) {
      const double x = 1.0 / nu, x0 = 1.0 / kNu[i - 1], x1 = 1.0 / kNu[i];
      return kK[i] + (kK[i - 1] - kK[i]) * (x - x1) / (x0 - x1);
    }
  }
  return 2.0 + 0.025 * (100.0 / nu);
}

}  // namespace conelab
