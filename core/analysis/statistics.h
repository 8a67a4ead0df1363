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

}  // namespace conelab
