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

// The coverage factor of an expanded uncertainty at about 95 % (95.45 %: k = 2 for infinite
// degrees of freedom) for `dof` effective degrees of freedom: Student's t (JCGM 100, table G.2).
// A fractional dof is rounded down (the table's rule); infinite or > 1e6 gives 2.
inline double CoverageFactor95(double dof) {
  static constexpr double kTable[] = {13.97, 4.53, 3.31, 2.87, 2.65, 2.52, 2.43, 2.37, 2.32, 2.28,
                                      2.25,  2.23, 2.21, 2.20, 2.18, 2.17, 2.16, 2.15, 2.14, 2.13};
  if (!(dof >= 1.0)) return kTable[0];
  if (!(dof <= 1e6)) return 2.0;
  const double nu = std::floor(dof);
  if (nu <= 20.0) return kTable[static_cast<int>(nu) - 1];
  // Beyond the table's rows: linear in 1/nu through (20, 2.13), (50, 2.05), (100, 2.025), (inf, 2).
  const double x = 1.0 / nu;
  if (nu <= 50.0) return 2.05 + (2.13 - 2.05) * (x - 1.0 / 50) / (1.0 / 20 - 1.0 / 50);
  if (nu <= 100.0) return 2.025 + (2.05 - 2.025) * (x - 1.0 / 100) / (1.0 / 50 - 1.0 / 100);
  return 2.0 + 0.025 * x / (1.0 / 100);
}

}  // namespace conelab
