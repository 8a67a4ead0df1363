#include "core/analysis/frequency_response.h"

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "core/analysis/sine_fit.h"
#include "core/analysis/statistics.h"
#include "core/math/random.h"
#include "core/math/units.h"

namespace conelab {
namespace {

// Points of a known model: order 1 (corner fc) or 2 (fn, zeta), delay tau, with noise of the
// stated uncertainties.
std::vector<ResponsePoint> Points(int order, double f0, double zeta, double tau, double u_db,
                                  double u_rad, uint64_t seed) {
  Rng rng(seed);
  std::vector<ResponsePoint> out;
  for (const double f : {0.1, 0.3, 0.5, 1.0, 1.5, 2.0, 2.5, 3.0, 3.5, 4.0, 6.0}) {
    const double x = f / f0;
    double gain = 0.0, phase = 0.0;
    if (order == 1) {
      gain = -10 * std::log10(1 + x * x);
      phase = -std::atan(x);
    } else {
      gain = -10 * std::log10((1 - x * x) * (1 - x * x) + 4 * zeta * zeta * x * x);
      phase = -std::atan2(2 * zeta * x, 1 - x * x);
    }
    phase -= kTwoPi * f * tau;
    ResponsePoint p;
    p.frequency_hz = f;
    p.gain_db = gain + u_db * rng.Normal();
    p.gain_u_db = u_db;
    p.phase_rad = WrapAngle(phase + u_rad * rng.Normal());
    p.phase_u_rad = u_rad;
    out.push_back(p);
  }
  return out;
}

TEST(IdentifyResponse, ExactDataOfEachOrderGiveItsParameters) {
  // A first-order device with a 20 ms delay (its phase passes -180 deg: unwrapped) ...
  const ResponseModel a = *IdentifyResponse(Points(1, 1.5, 0, 0.02, 1e-9, 1e-9, 1));
  EXPECT_EQ(a.order, 1);
  EXPECT_NEAR(a.bandwidth_hz, 1.5, 1e-6);
  EXPECT_NEAR(a.delay_s, 0.02, 1e-9);
  // ... and a second-order one: bandwidth fn sqrt(1 - 2 z^2 + sqrt((1 - 2 z^2)^2 + 1)).
  const ResponseModel b = *IdentifyResponse(Points(2, 2.0, 0.5, 0.005, 1e-9, 1e-9, 1));
  EXPECT_EQ(b.order, 2);
  EXPECT_NEAR(b.natural_hz, 2.0, 1e-6);
  EXPECT_NEAR(b.damping, 0.5, 1e-7);
  EXPECT_NEAR(b.bandwidth_hz, 2.0 * std::sqrt(0.5 + std::sqrt(1.25)), 1e-6);
  EXPECT_NEAR(b.delay_s, 0.005, 1e-9);
}

TEST(IdentifyResponse, UncertaintiesMatchTheScatterOverNoiseRealisations) {
  // GIVEN 200 noisy measurements of one second-order device (1e-3 dB, 0.01 deg)
  std::vector<double> bandwidth, damping, delay;
  double u_b = 0, u_z = 0, u_d = 0;
  const int trials = 200;
  for (int t = 0; t < trials; ++t) {
    const ResponseModel m =
        *IdentifyResponse(Points(2, 3.05, 0.707, 0.0195, 1e-3, DegToRad(0.01), static_cast<uint64_t>(100 + t)), 2);
    bandwidth.push_back(m.bandwidth_hz);
    damping.push_back(m.damping);
    delay.push_back(m.delay_s);
    u_b += m.bandwidth_u_hz * m.bandwidth_u_hz / trials;
    u_z += m.damping_u * m.damping_u / trials;
    u_d += m.delay_u_s * m.delay_u_s / trials;
  }
  auto std_of = [](const std::vector<double>& v) {
    double mean = 0, ss = 0;
    for (const double x : v) mean += x / static_cast<double>(v.size());
    for (const double x : v) ss += (x - mean) * (x - mean);
    return std::sqrt(ss / static_cast<double>(v.size() - 1));
  };
  // THEN each stated uncertainty is the scatter (200 trials: 5 % standard error; the Birge
  // scaling only ever raises them)
  EXPECT_NEAR(std::sqrt(u_b) / std_of(bandwidth), 1.0, 0.2);
  EXPECT_NEAR(std::sqrt(u_z) / std_of(damping), 1.0, 0.2);
  EXPECT_NEAR(std::sqrt(u_d) / std_of(delay), 1.0, 0.2);
}

TEST(IdentifyResponse, ChoosesTheOrderTheDataShow) {
  EXPECT_EQ(IdentifyResponse(Points(1, 1.5, 0, 0.0, 1e-3, 1e-4, 3))->order, 1);
  EXPECT_EQ(IdentifyResponse(Points(2, 3.0, 0.7, 0.0, 1e-3, 1e-4, 3))->order, 2);
}

TEST(IdentifyResponse, AScaleFactorIsTheDcGainNotTheBandwidth) {
  std::vector<ResponsePoint> points = Points(2, 3.05, 0.707, 0.0195, 1e-9, 1e-9, 1);
  for (ResponsePoint& p : points) p.gain_db += 0.05;
  const ResponseModel m = *IdentifyResponse(points, 2);
  EXPECT_NEAR(m.dc_gain_db, 0.05, 1e-8);
  EXPECT_NEAR(m.natural_hz, 3.05, 1e-6);
  EXPECT_NEAR(m.damping, 0.707, 1e-7);
}

TEST(IdentifyResponse, StartsWhereverTheDataLie) {
  // A DC gain far below 0 dB, and a phase already past -180 degrees at the lowest frequency
  // (5 to 10 Hz with 100 ms of delay: -212 deg at 5 Hz): found from several starts, the phase shifted by whole
  // turns so that it extrapolates to 0 at 0 Hz.
  std::vector<ResponsePoint> low = Points(2, 1.0, 0.7, 0.02, 1e-9, 1e-9, 1);
  for (ResponsePoint& p : low) p.gain_db -= 10.0;
  const ResponseModel a = *IdentifyResponse(low, 2);
  EXPECT_NEAR(a.natural_hz, 1.0, 1e-6);
  EXPECT_NEAR(a.dc_gain_db, -10.0, 1e-6);
  std::vector<ResponsePoint> high;
  for (const double f : {5.0, 6.0, 7.0, 8.0, 9.0, 10.0}) {
    const double x = f / 8.0;
    high.push_back({f, -10 * std::log10(1 + x * x), 1e-6,
                    WrapAngle(-std::atan(x) - kTwoPi * f * 0.1), 1e-6});
  }
  const ResponseModel b = *IdentifyResponse(high, 1);
  EXPECT_NEAR(b.bandwidth_hz, 8.0, 1e-4);
  EXPECT_NEAR(b.delay_s, 0.1, 1e-6);
}

TEST(CoverageFactor95, IsStudentsTAtJcgm100TableG2) {
  EXPECT_EQ(CoverageFactor95(1), 13.97);
  EXPECT_EQ(CoverageFactor95(4), 2.87);
  EXPECT_EQ(CoverageFactor95(6.999999999999999), 2.43);  // rounding, not the row below
  EXPECT_DOUBLE_EQ(CoverageFactor95(25), 2.11);
  EXPECT_DOUBLE_EQ(CoverageFactor95(45), 2.06);
  EXPECT_GT(CoverageFactor95(21), 2.11);
  EXPECT_LT(CoverageFactor95(21), 2.13);
  EXPECT_DOUBLE_EQ(CoverageFactor95(100), 2.025);
  EXPECT_EQ(CoverageFactor95(std::numeric_limits<double>::infinity()), 2.0);
}

TEST(IdentifyResponse, SaysWhatTheDataCannotDetermine) {
  // A second order on a first-order response: its damping runs away.
  const StatusOr<ResponseModel> second = IdentifyResponse(Points(1, 1.5, 0, 0, 1e-6, 1e-7, 1), 2);
  EXPECT_EQ(second.status().code(), StatusCode::kFailedPrecondition);
  EXPECT_NE(second.status().message().find("first order"), std::string::npos);
  // A corner far above every frequency measured.
  std::vector<ResponsePoint> low;
  for (const ResponsePoint& p : Points(1, 50.0, 0, 0, 1e-3, 1e-4, 1)) {
    if (p.frequency_hz <= 1.0) low.push_back(p);
  }
  const StatusOr<ResponseModel> corner = IdentifyResponse(low, 1);
  EXPECT_EQ(corner.status().code(), StatusCode::kFailedPrecondition);
  EXPECT_NE(corner.status().message().find("not determined"), std::string::npos);
}

TEST(IdentifyResponse, RefusesWhatCannotBeFitted) {
  std::vector<ResponsePoint> one = {ResponsePoint{1.0, -1.0, 0.1, -0.5, 0.01}};
  EXPECT_EQ(IdentifyResponse(one, 2).status().code(), StatusCode::kInvalidArgument);
  std::vector<ResponsePoint> bad = Points(1, 1.5, 0, 0, 1e-3, 1e-4, 1);
  bad[2].frequency_hz = -1.0;
  EXPECT_EQ(IdentifyResponse(bad).status().code(), StatusCode::kInvalidArgument);
  bad[2].frequency_hz = 1.0;
  bad[3].gain_db = std::nan("");
  EXPECT_EQ(IdentifyResponse(bad).status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(IdentifyResponse(Points(1, 1.5, 0, 0, 1e-3, 1e-4, 1), 3).status().code(),
            StatusCode::kInvalidArgument);
  std::vector<ResponsePoint> negative = Points(1, 1.5, 0, 0, 1e-3, 1e-4, 1);
  negative[0].gain_u_db = -1.0;
  EXPECT_EQ(IdentifyResponse(negative).status().code(), StatusCode::kInvalidArgument);
  // The same frequency many times is one frequency.
  std::vector<ResponsePoint> same(5, Points(1, 1.5, 0, 0, 1e-3, 1e-4, 1)[4]);
  EXPECT_EQ(IdentifyResponse(same, 1).status().code(), StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace conelab
