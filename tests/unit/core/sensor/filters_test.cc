#include "core/math/filters.h"

#include <cmath>

#include <gtest/gtest.h>

#include "core/analysis/sine_fit.h"
#include "core/math/units.h"

namespace conelab {
namespace {

TEST(FirstOrderLowPass, SampledSineHasTheContinuousGainAndPhase) {
  const double fc = 1.0, dt = 1e-3;
  for (const double f : {0.2, 1.0, 4.0}) {
    FirstOrderLowPass<1> lp(fc, dt);
    SineFitter in(f, 5.0, 5.0 + 10.0 / f), out(f, 5.0, 5.0 + 10.0 / f);
    for (int k = 0; k * dt < 5.0 + 10.0 / f + 0.01; ++k) {
      const double t = k * dt, u = std::sin(kTwoPi * f * t);
      in.Add(t, u);
      out.Add(t, lp.Step(Eigen::Array<double, 1, 1>::Constant(u))[0]);
    }
    const double gain = out.Solve()->amplitude / in.Solve()->amplitude;
    const double phase = WrapAngle(out.Solve()->phase_rad - in.Solve()->phase_rad);
    EXPECT_NEAR(20 * std::log10(gain), -10 * std::log10(1 + (f / fc) * (f / fc)), 1e-3) << f;
    EXPECT_NEAR(phase, -std::atan(f / fc), 1e-4) << f;
  }
}

TEST(Biquad, ButterworthCornerIsMinusThreeDecibelsAndDcIsOne) {
  const double fs = 1000.0, fc = 3.0;
  Biquad<1> lp(ButterworthLowPass2(fc, fs));
  const auto dc = Eigen::Array<double, 1, 1>::Constant(2.5);
  lp.Reset(dc);
  EXPECT_NEAR(lp.Step(dc)[0], 2.5, 1e-12);  // starts at rest, no transient
  Biquad<1> sine(ButterworthLowPass2(fc, fs));
  SineFitter fit(fc, 3.0, 6.0);
  for (int k = 0; k < 6100; ++k) {
    fit.Add(k / fs, sine.Step(Eigen::Array<double, 1, 1>::Constant(std::sin(kTwoPi * fc * k / fs)))[0]);
  }
  EXPECT_NEAR(fit.Solve()->amplitude, 1.0 / std::sqrt(2.0), 1e-3);
}

}  // namespace
}  // namespace conelab
