#include "core/sensor/imu_model.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "core/analysis/sine_fit.h"
#include "core/analysis/statistics.h"
#include "core/math/units.h"

namespace conelab {
namespace {

constexpr double kRate = 1000.0;

TEST(ImuModel, ErrorFreeSensorsReportTheirInputAtTheSampleRate) {
  ImuParams p;
  p.sample_rate_hz = 200.0;
  ImuModel imu(p, kRate, 1);
  const Eigen::Vector3d f(0.1, -0.2, 9.8), w(0.01, 0.02, -0.03);
  int samples = 0;
  for (int k = 1; k <= 1000; ++k) {
    ImuSample s;
    if (imu.Step(k / kRate, f, w, &s)) {
      ++samples;
      EXPECT_EQ(s.specific_force_m_s2, f);
      EXPECT_EQ(s.angular_rate_rad_s, w);
    }
  }
  EXPECT_EQ(samples, 200);
}

TEST(ImuModel, BiasScaleFactorMisalignmentSaturationAndQuantization) {
  ImuParams p;
  p.sample_rate_hz = kRate;
  p.gyro.bias = Eigen::Vector3d(0.01, 0, 0);
  p.gyro.scale_factor_error = Eigen::Vector3d(0.002, 0, 0);
  p.gyro.misalignment(1, 0) = 0.001;  // x input leaks into y
  p.accel.range = 10.0;
  p.accel.quantization = 0.01;
  ImuModel imu(p, kRate, 1);
  ImuSample s;
  ASSERT_TRUE(imu.Step(0.001, Eigen::Vector3d(0.123, 0, 25.0), Eigen::Vector3d(1.0, 0, 0), &s));
  EXPECT_NEAR(s.angular_rate_rad_s.x(), 1.002 + 0.01, 1e-12);
  EXPECT_NEAR(s.angular_rate_rad_s.y(), 0.001 * 1.002, 1e-12);
  EXPECT_NEAR(s.specific_force_m_s2.z(), 10.0, 1e-12);   // saturated
  EXPECT_NEAR(s.specific_force_m_s2.x(), 0.12, 1e-12);   // quantized to 0.01
}

TEST(ImuModel, WhiteNoiseHasTheStatedDensity) {
  // sigma per sample = density * sqrt(fs / 2) at fs = 1 kHz without low-pass.
  ImuParams p;
  p.sample_rate_hz = kRate;
  p.gyro.noise_density = 1e-3;
  ImuModel imu(p, kRate, 9);
  std::vector<double> x;
  for (int k = 1; k <= 100000; ++k) {
    ImuSample s;
    imu.Step(k / kRate, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), &s);
    x.push_back(s.angular_rate_rad_s.x());
  }
  EXPECT_NEAR(SampleStd(x), 1e-3 * std::sqrt(500.0), 0.01 * 1e-3 * std::sqrt(500.0));
  EXPECT_NEAR(Mean(x), 0.0, 5 * 1e-3 * std::sqrt(500.0) / std::sqrt(100000.0));
}

TEST(ImuModel, BandwidthIsASecondOrderButterworth) {
  // |H(f)| = 1 / sqrt(1 + (f / fc)^4): -3 dB at fc, -12 dB per octave beyond.
  for (const double f : {1.0, 3.0, 6.0}) {
    ImuParams p;
    p.sample_rate_hz = kRate;
    p.gyro.bandwidth_hz = 3.0;
    ImuModel imu(p, kRate, 1);
    SineFitter fit(f, 2.0, 2.0 + 10.0 / f);
    for (int k = 1; k / kRate < 2.0 + 10.0 / f + 0.01; ++k) {
      ImuSample s;
      imu.Step(k / kRate, Eigen::Vector3d::Zero(),
               Eigen::Vector3d(std::sin(kTwoPi * f * k / kRate), 0, 0), &s);
      fit.Add(k / kRate, s.angular_rate_rad_s.x());
    }
    const double expected = 1.0 / std::sqrt(1.0 + std::pow(f / 3.0, 4));
    EXPECT_NEAR(fit.Solve()->amplitude, expected, 2e-3) << f;
  }
}

TEST(ImuModel, SameSeedSameBits) {
  ImuParams p;
  p.sample_rate_hz = 200.0;
  p.accel.noise_density = 1e-3;
  p.gyro.bias_instability = 1e-4;
  ImuModel a(p, kRate, 77), b(p, kRate, 77), c(p, kRate, 78);
  bool differs = false;
  for (int k = 1; k <= 1000; ++k) {
    ImuSample sa, sb, sc;
    const bool due = a.Step(k / kRate, Eigen::Vector3d(0, 0, 9.8), Eigen::Vector3d::Zero(), &sa);
    b.Step(k / kRate, Eigen::Vector3d(0, 0, 9.8), Eigen::Vector3d::Zero(), &sb);
    c.Step(k / kRate, Eigen::Vector3d(0, 0, 9.8), Eigen::Vector3d::Zero(), &sc);
    if (!due) continue;
    EXPECT_EQ(sa.specific_force_m_s2, sb.specific_force_m_s2);
    differs = differs || sa.specific_force_m_s2 != sc.specific_force_m_s2;
  }
  EXPECT_TRUE(differs);
}

TEST(ImuModel, ADelayedAxisReportsItsInputThatManyPhysicsStepsLate) {
  ImuParams p;
  p.sample_rate_hz = 200.0;
  p.gyro.axis_delay_s = Eigen::Vector3d(0.017, 0.017, 0.0);
  p.accel.axis_delay_s = Eigen::Vector3d(0.0, 0.002, 0.0);
  ImuModel imu(p, kRate, 1);
  // A ramp input: a delay of d steps shows as the ramp's value d steps earlier, once the line has
  // filled; before that the first value is held (the device was at rest at it).
  for (int k = 1; k <= 400; ++k) {
    const double t = k / kRate;
    ImuSample s;
    if (!imu.Step(t, Eigen::Vector3d(t, t, t), Eigen::Vector3d(t, 2 * t, 3 * t), &s)) continue;
    const double late = std::max(k - 17, 1) / kRate;
    EXPECT_NEAR(s.angular_rate_rad_s.x(), late, 1e-12) << k;
    EXPECT_NEAR(s.angular_rate_rad_s.y(), 2 * late, 1e-12) << k;
    EXPECT_NEAR(s.angular_rate_rad_s.z(), 3 * t, 1e-12) << k;
    EXPECT_NEAR(s.specific_force_m_s2.x(), t, 1e-12) << k;
    EXPECT_NEAR(s.specific_force_m_s2.y(), std::max(k - 2, 1) / kRate, 1e-12) << k;
  }
}

TEST(ValidateImu, RejectsARateThatDoesNotDivideThePhysicsRate) {
  ImuParams p;
  p.sample_rate_hz = 300.0;
  EXPECT_NE(ValidateImu(p, kRate).message().find("sample_rate_hz"), std::string::npos);
  p.sample_rate_hz = 200.0;
  p.gyro.bandwidth_hz = 600.0;
  EXPECT_NE(ValidateImu(p, kRate).message().find("gyro.bandwidth_hz"), std::string::npos);
  p.gyro.bandwidth_hz = 3.0;
  p.accel.axis_delay_s.z() = -0.001;
  EXPECT_NE(ValidateImu(p, kRate).message().find("accel.axis_delay_s must be in [0, 0.1] s"),
            std::string::npos);
}

}  // namespace
}  // namespace conelab
