#include "core/math/random.h"

#include <cmath>
#include <vector>

#include <gtest/gtest.h>

namespace conelab {
namespace {

TEST(Rng, NormalDeviatesHaveTheMomentsAndTailsOfAStandardNormal) {
  Rng rng(2024);
  const int n = 2000000;
  double sum = 0, sum2 = 0, sum4 = 0;
  int beyond2 = 0, beyond3 = 0, beyond4 = 0;
  for (int k = 0; k < n; ++k) {
    const double x = rng.Normal();
    sum += x;
    sum2 += x * x;
    sum4 += x * x * x * x;
    beyond2 += std::fabs(x) > 2.0;
    beyond3 += std::fabs(x) > 3.0;
    beyond4 += std::fabs(x) > 4.0;
  }
  const double mean = sum / n, var = sum2 / n - mean * mean;
  EXPECT_NEAR(mean, 0.0, 5.0 / std::sqrt(n));
  EXPECT_NEAR(var, 1.0, 5.0 * std::sqrt(2.0 / n));
  EXPECT_NEAR(sum4 / n, 3.0, 0.03);  // kurtosis of a normal
  // Two-sided tail probabilities: erfc(k / sqrt 2).
  EXPECT_NEAR(beyond2 / double(n), std::erfc(2.0 / std::sqrt(2.0)), 5e-4);
  EXPECT_NEAR(beyond3 / double(n), std::erfc(3.0 / std::sqrt(2.0)), 1e-4);
  EXPECT_NEAR(beyond4 / double(n), std::erfc(4.0 / std::sqrt(2.0)), 2e-5);
}

TEST(Rng, SameSeedSameSequenceAndDerivedStreamsDiffer) {
  Rng a(9), b(9), c(Rng::Derive(9, 1));
  for (int k = 0; k < 1000; ++k) {
    const double x = a.Normal();
    EXPECT_EQ(x, b.Normal());
    EXPECT_NE(x, c.Normal());
  }
  for (int k = 0; k < 1000; ++k) {
    const double u = a.Uniform();
    EXPECT_GT(u, 0.0);
    EXPECT_LT(u, 1.0);
  }
}

}  // namespace
}  // namespace conelab
