#include "core/analysis/sine_fit.h"

#include <cmath>

#include <gtest/gtest.h>

#include "core/analysis/statistics.h"
#include "core/math/random.h"
#include "core/math/units.h"

namespace conelab {
namespace {

TEST(SineFitter, RecoversAmplitudePhaseOffsetAndDriftFromNoisyData) {
  // GIVEN y = A sin(wt + phi) + c + d (t - t_mid) + noise, over whole periods
  Rng rng(5);
  const double f = 1.7, A = 0.3, phi = -0.8, c = 0.05, d = 0.002, sigma = 0.01;
  const double start = 3.0, end = start + 20.0 / f;
  SineFitter fitter(f, start, end);
  int n = 0;
  for (double t = 0.0; t < 20.0; t += 0.002) {
    fitter.Add(t, A * std::sin(kTwoPi * f * t + phi) + c + d * (t - 0.5 * (start + end)) +
                      sigma * rng.Normal());
    n += t >= start && t <= end;
  }
  // WHEN fitted
  const SineFit fit = *fitter.Solve();
  // THEN every parameter is recovered within a few standard errors (sigma * sqrt(2 / n) for the
  // amplitude, / A for the phase)
  const double se = sigma * std::sqrt(2.0 / n);
  EXPECT_EQ(fit.samples, n);
  EXPECT_NEAR(fit.amplitude, A, 4 * se);
  EXPECT_NEAR(fit.phase_rad, phi, 4 * se / A);
  EXPECT_NEAR(fit.offset, c, 4 * se);
  EXPECT_NEAR(fit.drift_per_s, d, 4 * sigma * std::sqrt(12.0 / n) / (end - start));
  EXPECT_NEAR(fit.residual_rms, sigma, 0.05 * sigma);
}

TEST(SineFitter, ExactDataGivesExactParameters) {
  SineFitter fitter(0.5, 0.0, 10.0);
  for (double t = 0.0; t <= 10.0; t += 0.01) fitter.Add(t, 2.0 * std::cos(kPi * t));
  const SineFit fit = *fitter.Solve();
  EXPECT_NEAR(fit.amplitude, 2.0, 1e-12);
  EXPECT_NEAR(fit.phase_rad, kPi / 2, 1e-12);  // cos = sin(. + pi/2)
  EXPECT_NEAR(fit.drift_per_s, 0.0, 1e-12);
  EXPECT_LT(fit.residual_rms, 1e-6);
}

TEST(SineFitter, RefusesTooFewSamples) {
  SineFitter fitter(1.0, 0.0, 1.0);
  fitter.Add(0.5, 1.0);
  EXPECT_EQ(fitter.Solve().status().code(), StatusCode::kFailedPrecondition);
}

TEST(WrapAngle, MapsIntoTheHalfOpenInterval) {
  EXPECT_DOUBLE_EQ(WrapAngle(3 * kPi), kPi);
  EXPECT_DOUBLE_EQ(WrapAngle(-kPi), kPi);
  EXPECT_NEAR(WrapAngle(-2.5 * kPi), -0.5 * kPi, 1e-15);
}

TEST(Statistics, BesselStandardDeviation) {
  // Sample std of {2, 4, 4, 4, 5, 5, 7, 9}: mean 5, sum of squares 32, / (8 - 1).
  const std::vector<double> x{2, 4, 4, 4, 5, 5, 7, 9};
  EXPECT_DOUBLE_EQ(Mean(x), 5.0);
  EXPECT_DOUBLE_EQ(SampleStd(x), std::sqrt(32.0 / 7.0));
  EXPECT_EQ(SampleStd({1.0}), 0.0);
}

}  // namespace
}  // namespace conelab
