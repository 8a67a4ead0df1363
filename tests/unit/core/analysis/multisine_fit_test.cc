#include "core/analysis/multisine_fit.h"

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "core/analysis/statistics.h"
#include "core/math/random.h"
#include "core/math/units.h"

namespace conelab {
namespace {

TEST(MotionComponents, AxisFrequenciesFirstThenHarmonicsAndIntermodulation) {
  // A 2:1 dual cone over 10 s: 2 and 1 Hz, then 4, 2 (skip: already), 3 (1+2), 1 (skip), 6, 3
  // (skip), 5 (2*2+1), 3 (skip), 4 (skip: 2+2*1)...
  const std::vector<double> f = MotionComponents({2.0, 1.0}, 10.0);
  ASSERT_GE(f.size(), 4u);
  EXPECT_DOUBLE_EQ(f[0], 2.0);
  EXPECT_DOUBLE_EQ(f[1], 1.0);
  for (const double want : {3.0, 4.0, 5.0, 6.0}) {
    EXPECT_NE(std::find(f.begin(), f.end(), want), f.end()) << want;
  }
  for (size_t i = 0; i < f.size(); ++i) {
    for (size_t j = i + 1; j < f.size(); ++j) EXPECT_GE(std::fabs(f[i] - f[j]), 0.1);
  }
}

TEST(MotionComponents, LeavesOutWhatTheWindowCannotResolve) {
  // 1.02 and 1 Hz over 10 s: the difference (0.02 Hz) is below 1/T and so is 1.02 vs 1.
  const std::vector<double> f = MotionComponents({1.02, 1.0}, 10.0);
  EXPECT_DOUBLE_EQ(f[0], 1.02);
  for (size_t i = 1; i < f.size(); ++i) EXPECT_GE(std::fabs(f[i] - 1.02), 0.1) << f[i];
  // A single axis: the fundamental and its 2nd and 3rd harmonics.
  EXPECT_EQ(MotionComponents({4.0}, 1.0), (std::vector<double>{4.0, 8.0, 12.0}));
}

TEST(MultiSineFitter, ExactDataGiveExactParametersOnTwoChannels) {
  // GIVEN two channels of sinusoids at 2 and 1 Hz with a 3rd component, an offset and a drift,
  // over a window that is not a whole number of the 2 Hz component's periods
  const std::vector<double> f = {2.0, 1.0, 3.0};
  MultiSineFitter fitter(f, 2, 2, 1.0, 6.3);
  const double t_mid = 0.5 * (1.0 + 6.3);
  for (double t = 0.0; t < 8.0; t += 0.001) {
    const double y[2] = {0.3 * std::sin(kTwoPi * 2 * t + 0.4) + 0.02 * std::sin(kTwoPi * 3 * t) +
                             0.01 + 0.002 * (t - t_mid),
                         0.2 * std::sin(kTwoPi * 1 * t - 1.1) - 0.005 * (t - t_mid)};
    fitter.Add(t, y);
  }
  const MultiSineFit fit = *fitter.Solve();
  ASSERT_EQ(fit.frequencies_fitted, 3);
  const ChannelEstimate& a = fit.channels[0];
  EXPECT_NEAR(a.sines[0].amplitude, 0.3, 1e-11);
  EXPECT_NEAR(a.sines[0].phase_rad, 0.4, 1e-10);
  EXPECT_NEAR(a.sines[2].amplitude, 0.02, 1e-11);
  EXPECT_NEAR(a.sines[1].amplitude, 0.0, 1e-11);
  EXPECT_NEAR(a.offset, 0.01, 1e-11);
  EXPECT_NEAR(a.drift_per_s, 0.002, 1e-11);
  const ChannelEstimate& b = fit.channels[1];
  EXPECT_NEAR(b.sines[1].amplitude, 0.2, 1e-11);
  EXPECT_NEAR(b.sines[1].phase_rad, -1.1, 1e-10);
  EXPECT_NEAR(b.drift_per_s, -0.005, 1e-11);
  // No residual: no noise, and every uncertainty is (numerically) zero. (The residual comes from
  // the normal equations, y'y - x'B'y: its floor is the sums' rounding, ~1e-7 of the signal.)
  EXPECT_LT(a.residual_rms, 1e-7 * 0.3);
  EXPECT_LT(a.drift_u_per_s, 1e-9);
}

TEST(MultiSineFitter, ASinusoidTheModelContainsDoesNotLeakIntoTheDrift) {
  // GIVEN a 1 Hz component of 1 % of a 2 Hz motion over 3 s (1.5 of the 1 Hz periods... no: 3 of
  // them, but the 2 Hz fit alone would see it through the window's asymmetry at 2.5 s)
  const double T = 2.5;
  auto drift = [&](const std::vector<double>& f) {
    MultiSineFitter fitter(f, 1, 1, 0.0, T);
    for (double t = 0.0; t <= T; t += 0.001) {
      const double y = 0.07 * std::sin(kTwoPi * 2 * t) + 0.0007 * std::cos(kTwoPi * 1 * t);
      fitter.Add(t, &y);
    }
    return fitter.Solve()->channels[0].drift_per_s;
  };
  // THEN without the 1 Hz component the slope absorbs it; with it, there is none
  EXPECT_GT(std::fabs(drift({2.0})) / 0.07 * 100, 0.01);  // > 0.01 %/s of false drift
  EXPECT_NEAR(drift({2.0, 1.0}), 0.0, 1e-12);
}

// The Monte Carlo truth of the fit's uncertainty: the scatter of the estimates over many noise
// realisations, against the root mean square of the uncertainties each fit gives itself.
struct McResult {
  double drift_scatter, drift_u, amplitude_scatter, amplitude_u;
};
template <typename Noise>
McResult MonteCarlo(Noise noise, int trials) {
  const double fs = 100.0, T = 10.0, f = 4.0;
  std::vector<double> drift, amplitude;
  double drift_u2 = 0.0, amplitude_u2 = 0.0;
  Rng rng(11);
  for (int trial = 0; trial < trials; ++trial) {
    MultiSineFitter fitter({f, 2 * f, 3 * f}, 1, 1, 0.0, T);
    double state = 0.0;
    for (int i = 0; i < static_cast<int>(T * fs); ++i) {
      const double t = i / fs;
      const double y = 0.07 * std::sin(kTwoPi * f * t) + noise(&rng, &state);
      fitter.Add(t, &y);
    }
    const ChannelEstimate c = fitter.Solve()->channels[0];
    drift.push_back(c.drift_per_s);
    amplitude.push_back(c.sines[0].amplitude);
    drift_u2 += c.drift_u_per_s * c.drift_u_per_s / trials;
    amplitude_u2 += c.sines[0].amplitude_u * c.sines[0].amplitude_u / trials;
  }
  const McResult r{SampleStd(drift), std::sqrt(drift_u2), SampleStd(amplitude),
                   std::sqrt(amplitude_u2)};
  std::printf("u / scatter: drift %.3f, amplitude %.3f\n", r.drift_u / r.drift_scatter,
              r.amplitude_u / r.amplitude_scatter);
  return r;
}

TEST(MultiSineFitter, UncertaintyOfWhiteNoiseMatchesItsScatter) {
  const McResult r = MonteCarlo([](Rng* rng, double*) { return 1e-3 * rng->Normal(); }, 300);
  // 300 trials: the scatter's own relative standard error is 1/sqrt(2 * 299) = 4 %. The drift's
  // is stated conservatively: a random walk enters the noise model whenever it lowers the Allan
  // fit's chi-square by 2, and white noise over a few Allan points often does (measured 1.51; a
  // stricter choice understated single runs of the device by half, docs/analysis.md).
  EXPECT_GT(r.drift_u / r.drift_scatter, 0.85);
  EXPECT_LT(r.drift_u / r.drift_scatter, 1.7);
  EXPECT_GT(r.amplitude_u / r.amplitude_scatter, 0.85);
  EXPECT_LT(r.amplitude_u / r.amplitude_scatter, 1.35);
}

TEST(MultiSineFitter, UncertaintyOfARandomWalkMatchesItsScatter) {
  // A random walk (a fusion filter's tilt error over a window shorter than its time constant)
  // plus white noise: the white-noise formula would understate the drift's scatter 39-fold.
  const McResult r = MonteCarlo(
      [](Rng* rng, double* state) {
        *state += 1e-4 * rng->Normal();
        return *state + 1e-4 * rng->Normal();
      },
      300);
  EXPECT_GT(r.drift_u / r.drift_scatter, 0.8);
  EXPECT_LT(r.drift_u / r.drift_scatter, 1.25);
  EXPECT_GT(r.amplitude_u / r.amplitude_scatter, 0.8);
  EXPECT_LT(r.amplitude_u / r.amplitude_scatter, 1.25);
}

TEST(MultiSineFitter, DropsOptionalComponentsThatMakeTheModelSingular) {
  // 30 Hz sampled at 20 Hz aliases onto 10 Hz = 0 + ... : with 10 Hz samples of a 1 Hz motion,
  // a 10 Hz component is constant and a 30 Hz one too: both collinear with the offset.
  MultiSineFitter fitter({1.0, 10.0, 30.0}, 1, 1, 0.0, 10.0);
  for (int i = 0; i <= 100; ++i) {
    const double t = i * 0.1, y = std::sin(kTwoPi * t);
    fitter.Add(t, &y);
  }
  const MultiSineFit fit = *fitter.Solve();
  EXPECT_EQ(fit.frequencies_fitted, 1);
  EXPECT_NEAR(fit.channels[0].sines[0].amplitude, 1.0, 1e-9);
}

TEST(MultiSineFitter, RefusesANonFiniteSampleInsteadOfPrintingNan) {
  MultiSineFitter fitter({1.0}, 1, 1, 0.0, 10.0);
  for (int i = 0; i <= 1000; ++i) {
    const double t = i * 0.01, y = i == 500 ? std::nan("") : std::sin(kTwoPi * t);
    fitter.Add(t, &y);
  }
  const StatusOr<MultiSineFit> fit = fitter.Solve();
  EXPECT_EQ(fit.status().code(), StatusCode::kFailedPrecondition);
  EXPECT_NE(fit.status().message().find("1 samples were not finite"), std::string::npos);
}

TEST(MultiSineFitter, TooFewSamplesForANoiseModelStillStateTheirNoise) {
  // 12 samples of a noisy sine (one period of 10 Hz at 100 Hz plus two): no Allan variance can
  // be formed; the residual as white noise gives the uncertainty, not a zero.
  MultiSineFitter fitter({10.0}, 1, 1, 0.0, 0.11);
  Rng rng(4);
  for (int i = 0; i <= 11; ++i) {
    const double t = i * 0.01, y = std::sin(kTwoPi * 10 * t) + 0.01 * rng.Normal();
    fitter.Add(t, &y);
  }
  const ChannelEstimate c = fitter.Solve()->channels[0];
  EXPECT_GT(c.drift_u_per_s, 0.0);
  EXPECT_GT(c.sines[0].amplitude_u, 0.001);
  EXPECT_LT(c.sines[0].amplitude_u, 0.03);
}

TEST(MultiSineFitter, RefusesTooFewSamples) {
  MultiSineFitter fitter({1.0}, 1, 1, 0.0, 1.0);
  const double y = 0.0;
  fitter.Add(0.5, &y);
  EXPECT_EQ(fitter.Solve().status().code(), StatusCode::kFailedPrecondition);
}

}  // namespace
}  // namespace conelab

namespace conelab {
namespace {

// Probes next to the carrier measure the noise its estimate sees, and tell amplitude noise from
// phase noise: a carrier whose amplitude wanders (1 + m(t)) sin(wt) has no phase noise at all.
TEST(MultiSineFitter, ProbesTellAmplitudeNoiseFromPhaseNoise) {
  const double fs = 100.0, T = 10.0, f = 4.0, A = 0.07;
  for (const bool amplitude_noise : {true, false}) {
    std::vector<double> amplitude, phase;
    double amplitude_u2 = 0.0, phase_u2 = 0.0;
    const int trials = 200;
    Rng rng(3);
    for (int trial = 0; trial < trials; ++trial) {
      MultiSineFitter fitter({f, 2 * f, 3 * f}, 1, 1, 0.0, T, /*probes=*/true);
      double m = 0.0;
      for (int i = 0; i < static_cast<int>(T * fs); ++i) {
        const double t = i / fs;
        m = 0.9 * m + 5e-3 * rng.Normal();  // correlated over 0.1 s: flat below 1.6 Hz
        const double y = amplitude_noise ? A * (1 + m) * std::sin(kTwoPi * f * t)
                                         : A * std::sin(kTwoPi * f * t + m);
        fitter.Add(t, &y);
      }
      const SineEstimate s = fitter.Solve()->channels[0].sines[0];
      amplitude.push_back(s.amplitude);
      phase.push_back(s.phase_rad);
      amplitude_u2 += s.amplitude_u * s.amplitude_u / trials;
      phase_u2 += s.phase_u_rad * s.phase_u_rad / trials;
    }
    // THEN each uncertainty matches its own scatter (200 trials: 5 % standard error), and the
    // noise that is not there is small. (The probes sample the noise at 2/T and 3/T from the
    // carrier: a modulation correlated over more than ~T/10 is steeper there than where it acts,
    // and its uncertainty is understated — docs/analysis.md.)
    const double a_ratio = std::sqrt(amplitude_u2) / SampleStd(amplitude);
    const double p_ratio = std::sqrt(phase_u2) / SampleStd(phase);
    std::printf("%s noise: u / scatter amplitude %.3f, phase %.3f\n",
                amplitude_noise ? "amplitude" : "phase", a_ratio, p_ratio);
    if (amplitude_noise) {
      EXPECT_GT(a_ratio, 0.75);
      EXPECT_LT(a_ratio, 1.25);
      EXPECT_LT(std::sqrt(phase_u2) * A, 0.2 * std::sqrt(amplitude_u2));
    } else {
      EXPECT_GT(p_ratio, 0.75);
      EXPECT_LT(p_ratio, 1.25);
      EXPECT_LT(std::sqrt(amplitude_u2), 0.2 * std::sqrt(phase_u2) * A);
    }
  }
}

}  // namespace
}  // namespace conelab

namespace conelab {
namespace {

TEST(MultiSineFitter, LeavesOutAComponentTheWindowCannotTellFromTheDrift) {
  // GIVEN a 2 Hz motion with noise over 3 s, and optional components at 0.2 Hz (0.6 cycles in the
  // window: nearly a line over it; with it the drift's variance is 31 times what it is without)
  // and 4 Hz (well resolved)
  auto fit = [](const std::vector<double>& f) {
    MultiSineFitter fitter(f, 1, 1, 0.0, 3.0);
    Rng rng(9);
    for (int i = 0; i <= 300; ++i) {
      const double t = i * 0.01, y = 0.05 * std::sin(kTwoPi * 2 * t) + 1e-4 * rng.Normal();
      fitter.Add(t, &y);
    }
    return *fitter.Solve();
  };
  const MultiSineFit minimal = fit({2.0});
  const MultiSineFit offered = fit({2.0, 4.0, 0.2});
  // THEN the 0.2 Hz component is left out and the 4 Hz one kept: the drift is as certain as
  // without them
  EXPECT_EQ(offered.frequencies_fitted, 2);
  EXPECT_LT(offered.channels[0].drift_u_per_s, 2.0 * minimal.channels[0].drift_u_per_s);
  EXPECT_NEAR(offered.channels[0].sines[1].amplitude, 0.0, 1e-4);
}

}  // namespace
}  // namespace conelab
