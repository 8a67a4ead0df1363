#include "rig/point_runner.h"

#include <cmath>
#include <cstdio>

#include <gtest/gtest.h>

#include "core/math/rotation.h"
#include "core/math/units.h"
#include "rig/campaign.h"
#include "rig/twin/twin_rig.h"
#include "rig/twin/simulation.h"

namespace conelab::rig {
namespace {

SimulatedPoint Point(const MotionSpec& motion, const std::string& device) {
  SimulatedPoint s;
  s.point.motion = motion;
  s.device = *ParseDeviceProfile(device);
  s.seed = 7;
  return s;
}

TEST(RunSimulatedPoint, IdealDeviceReadsZeroDecibelsWhileTheServoAttenuates) {
  // GIVEN the ideal device at frequencies where the legs' servo lag is visible
  for (const double f : {0.2, 1.0, 2.5, 4.0}) {
    const double angle = DegToRad(f < 2 ? 8.0 : 3.5);
    const StatusOr<PointResult> r = RunSimulatedPoint(Point(ClassicalCone{angle, f}, "ideal"));
    ASSERT_TRUE(r.ok()) << r.status().ToString();
    for (const AxisResult& a : {*r->roll, *r->pitch}) {
      // THEN the sensitivity against the actual pose is 0 dB to a few hundredths
      EXPECT_LT(std::fabs(a.sensitivity_db), 0.02) << f;
      EXPECT_LT(std::fabs(a.phase_rad), DegToRad(0.1)) << f;
      EXPECT_EQ(a.frequency_hz, f);
      // even though the platform does not track its command exactly at the higher frequencies
      if (f >= 2.5) {
        EXPECT_LT(a.tracking_gain, 0.97) << f;
      }
    }
  }
}

TEST(RunSimulatedPoint, TheIdealDeviceReadsNoErrorOnEveryMotion) {
  // GIVEN the ideal device (its tilt is its frame's, exactly) on every kind of motion, the
  // attitude cone with the paper's deflection about X (1 degree)
  const MotionSpec motions[] = {
      ClassicalCone{DegToRad(3.0), 2.0},
      AttitudeCone{ClassicalCone{DegToRad(3.0), 2.0}, EulerZyx{0.0, 0.0, 0.0}},
      AttitudeCone{ClassicalCone{DegToRad(3.0), 2.0}, EulerZyx{DegToRad(1.0), 0.0, 0.0}},
      DualFrequencyCone{DegToRad(3.0), 2.0, 1.0},
      ClassicalCone{DegToRad(3.0), 2.0, /*reversed=*/true},
      DualFrequencyCone{DegToRad(3.0), 2.0, 1.0, /*reversed=*/true},
      TurntableSwing{SwingAxis::kRoll, DegToRad(3.0), 2.0},
      TurntableSwing{SwingAxis::kPitch, DegToRad(3.0), 2.0},
  };
  for (size_t k = 0; k < std::size(motions); ++k) {
    SimulatedPoint p = Point(motions[k], "ideal");
    p.point.periods = 10;
    const StatusOr<PointResult> r = RunSimulatedPoint(p);
    ASSERT_TRUE(r.ok()) << r.status().ToString();
    for (const std::optional<AxisResult>& a : {r->roll, r->pitch}) {
      if (!a) continue;
      // THEN S = 0 dB, no phase and no drift, to the estimator's numerical floor
      EXPECT_LT(std::fabs(a->sensitivity_db), 1e-5) << "motion " << k;
      EXPECT_LT(std::fabs(RadToDeg(a->phase_rad)), 1e-4) << "motion " << k;
      EXPECT_LT(std::fabs(a->relative_drift_pct_s), 1e-4) << "motion " << k;
    }
  }
}

TEST(RunSimulatedPoint, AMountTiltedAboutYReadsRollHighByTheGeometry) {
  // GIVEN the ideal device on an attitude cone whose mount is tilted by theta about Y: the
  // reference is the platform's tilt, and the device's frame sees the roll of the cone through
  // the tilted mount, 1 / cos(theta) larger (docs: PAPER.md's reading notes)
  const double theta = DegToRad(1.0);
  SimulatedPoint p =
      Point(AttitudeCone{ClassicalCone{DegToRad(3.0), 2.0}, EulerZyx{0.0, theta, 0.0}}, "ideal");
  p.point.periods = 10;
  const StatusOr<PointResult> r = RunSimulatedPoint(p);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  // THEN S(roll) = 20 lg(1 / cos theta) = 1.32e-3 dB, pitch 0, and the tilt offset is theta (to
  // second order in the cone angle: alpha^2 theta / 4 = 7e-4 deg)
  EXPECT_NEAR(r->roll->sensitivity_db, 20 * std::log10(1 / std::cos(theta)), 1e-5);
  EXPECT_LT(std::fabs(r->pitch->sensitivity_db), 1e-5);
  EXPECT_NEAR(r->pitch->tilt_offset_rad, theta, DegToRad(1e-3));
  EXPECT_LT(std::fabs(r->roll->relative_drift_pct_s), 1e-4);
}

TEST(RunSimulatedPoint, LowPassDeviceMatchesTheFirstOrderResponse) {
  const double fc = 1.5;
  for (const double f : {0.3, 1.5, 3.0}) {
    const StatusOr<PointResult> r =
        RunSimulatedPoint(Point(ClassicalCone{DegToRad(4.0), f}, "lowpass:fc=1.5"));
    ASSERT_TRUE(r.ok()) << r.status().ToString();
    for (const AxisResult& a : {*r->roll, *r->pitch}) {
      EXPECT_NEAR(a.sensitivity_db, -10 * std::log10(1 + (f / fc) * (f / fc)), 0.01) << f;
      EXPECT_NEAR(a.phase_rad, -std::atan(f / fc), DegToRad(0.2)) << f;
    }
  }
}

TEST(RunSimulatedPoint, RawImuSamplesReachTheObserverForMemsDevicesOnly) {
  // GIVEN a MEMS device and an observer that asks for raw samples
  std::vector<ImuSample> samples;
  PointObserver observer;
  observer.on_imu = [&](const ImuSample& s) { samples.push_back(s); };
  const SimulatedPoint p = Point(ClassicalCone{DegToRad(3.0), 2.0}, "bw-vg500");
  ASSERT_TRUE(RunSimulatedPoint(p, &observer).ok());
  // THEN they come at the device's 200 Hz, and at rest the accelerometer reads 1 g
  ASSERT_GT(samples.size(), 500u);
  EXPECT_NEAR(samples[1].t_s - samples[0].t_s, 0.005, 1e-9);
  EXPECT_NEAR(samples.front().specific_force_m_s2.norm(), kStandardGravity_m_s2, 0.05);
  // AND an ideal device has none (it has no sensors)
  samples.clear();
  ASSERT_TRUE(RunSimulatedPoint(Point(ClassicalCone{DegToRad(3.0), 2.0}, "ideal"), &observer).ok());
  EXPECT_TRUE(samples.empty());
}

TEST(RunSimulatedPoint, StopRampsHomeAndReportsCancelled) {
  std::atomic<bool> stop{false};
  PointObserver observer;
  observer.stop = &stop;
  std::vector<CycleSample> cycles;
  observer.on_cycle = [&](const CycleSample& c) {
    cycles.push_back(c);
    if (c.t_s > 2.0) stop.store(true);
  };
  SimulatedPoint p = Point(ClassicalCone{DegToRad(5.0), 1.0}, "ideal");
  p.point.periods = 20;
  const StatusOr<PointResult> r = RunSimulatedPoint(p, &observer);
  EXPECT_EQ(r.status().code(), StatusCode::kCancelled);
  // The run ended about one ramp (1 s) after the stop, far before its 25 s, back at home.
  EXPECT_LT(cycles.back().t_s, 3.5);
  EXPECT_LT(TiltAngle(cycles.back().commanded.q_BP), 1e-7);  // the smoothstep tail, ~10 u^3
}

TEST(RunSimulatedPoint, TurntableSwingHasOneAxis) {
  const StatusOr<PointResult> r = RunSimulatedPoint(
      Point(TurntableSwing{SwingAxis::kPitch, DegToRad(5.0), 2.0}, "lowpass:fc=2"));
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_FALSE(r->roll.has_value());
  ASSERT_TRUE(r->pitch.has_value());
  EXPECT_NEAR(r->pitch->sensitivity_db, -10 * std::log10(2.0), 0.01);
  EXPECT_NEAR(r->pitch->platform_amplitude_rad, DegToRad(5.0), DegToRad(0.05));
}

TEST(RunSimulatedPoint, DualFrequencyFitsEachAxisAtItsOwnFrequency) {
  const StatusOr<PointResult> r =
      RunSimulatedPoint(Point(DualFrequencyCone{DegToRad(5.0), 2.0, 0.5}, "lowpass:fc=1"));
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_EQ(r->roll->frequency_hz, 2.0);
  EXPECT_EQ(r->pitch->frequency_hz, 0.5);
  EXPECT_NEAR(r->roll->sensitivity_db, -10 * std::log10(5.0), 0.02);
  EXPECT_NEAR(r->pitch->sensitivity_db, -10 * std::log10(1.25), 0.02);
  // Frequencies the window cannot tell apart (1.2 and 1 Hz over 3 s: 0.2 Hz < 1/T) are each
  // fitted at their own axis, not at one shared frequency.
  SimulatedPoint close = Point(DualFrequencyCone{DegToRad(3.0), 1.2, 1.0}, "lowpass:fc=1");
  close.point.periods = 3;
  const StatusOr<PointResult> c = RunSimulatedPoint(close);
  ASSERT_TRUE(c.ok()) << c.status().ToString();
  EXPECT_EQ(c->pitch->frequency_hz, 1.0);
  EXPECT_NEAR(c->roll->sensitivity_db, -10 * std::log10(1 + 1.44), 0.05);
  EXPECT_NEAR(c->pitch->sensitivity_db, -10 * std::log10(2.0), 0.05);
  EXPECT_LT(std::fabs(c->pitch->relative_drift_pct_s), 0.05);
}

TEST(RunSimulatedPoint, RefusesAConeBeyondTheEnvelopeNamingTheLimit) {
  const StatusOr<PointResult> r =
      RunSimulatedPoint(Point(ClassicalCone{DegToRad(12.0), 4.0}, "ideal"));
  EXPECT_EQ(r.status().code(), StatusCode::kOutOfRange);
  EXPECT_NE(r.status().message().find("leg_speed"), std::string::npos) << r.status().message();
  SimulatedPoint bad = Point(ClassicalCone{DegToRad(2.0), 1.0}, "ideal");
  bad.point.periods = 0;
  EXPECT_NE(RunSimulatedPoint(bad).status().message().find("periods"), std::string::npos);
}

TEST(RunCampaign, ParallelRunIsBitIdenticalToSerialAndReplicatesDiffer) {
  Campaign c;
  c.replicates = 3;
  for (const double f : {0.5, 2.0, 3.0}) {
    PlannedPoint p;
    p.point.motion = ClassicalCone{DegToRad(3.0), f};
    p.device = {"bw-vg500", *ParseDeviceProfile("bw-vg500")};
    p.seed = static_cast<uint64_t>(f * 10);
    c.points.push_back(p);
  }
  TwinRig twin({});
  const StatusOr<CampaignResult> serial = RunCampaign(twin, c, 1, nullptr);
  const StatusOr<CampaignResult> parallel = RunCampaign(twin, c, 2, nullptr);
  ASSERT_TRUE(serial.ok() && parallel.ok());
  for (size_t i = 0; i < c.points.size(); ++i) {
    for (int r = 0; r < 3; ++r) {
      const AxisResult& a = *serial->results[i][static_cast<size_t>(r)].roll;
      const AxisResult& b = *parallel->results[i][static_cast<size_t>(r)].roll;
      EXPECT_EQ(a.sensitivity_db, b.sensitivity_db);
      EXPECT_EQ(a.relative_drift_pct_s, b.relative_drift_pct_s);
    }
    EXPECT_NE(serial->results[i][0].roll->sensor_amplitude_rad,
              serial->results[i][1].roll->sensor_amplitude_rad);
  }
  std::vector<AxisResult> reps;
  for (const PointResult& r : serial->results[0]) reps.push_back(*r.roll);
  const AxisStatistics s = Summarize(reps);
  EXPECT_EQ(s.replicates, 3);
  EXPECT_GT(s.std.sensitivity_db, 0.0);
  EXPECT_NEAR(s.mean.sensitivity_db,
              (reps[0].sensitivity_db + reps[1].sensitivity_db + reps[2].sensitivity_db) / 3, 1e-15);
}

}  // namespace
}  // namespace conelab::rig

namespace conelab::rig {
namespace {

TEST(RunSimulatedPoint, ALinearDeviceReadsTheSameOnTheConeAndTheTurntable) {
  // GIVEN a linear device (a first-order low-pass) on a classical cone and on turntable swings of
  // the same amplitude and frequency: its response does not depend on how the tilt is made
  const double fc = 1.5;
  for (const double f : {0.5, 2.0}) {
    const StatusOr<PointResult> cone = RunSimulatedPoint(
        Point(ClassicalCone{DegToRad(4.0), f}, "lowpass:fc=1.5"));
    const StatusOr<PointResult> roll = RunSimulatedPoint(
        Point(TurntableSwing{SwingAxis::kRoll, DegToRad(4.0), f}, "lowpass:fc=1.5"));
    const StatusOr<PointResult> pitch = RunSimulatedPoint(
        Point(TurntableSwing{SwingAxis::kPitch, DegToRad(4.0), f}, "lowpass:fc=1.5"));
    ASSERT_TRUE(cone.ok() && roll.ok() && pitch.ok());
    // THEN S and phase agree (a cone's ZYX roll and pitch of a 4 degree tilt differ from a pure
    // swing's only at 1e-4 of the amplitude) and both are the analytic response
    const double s_true = -10 * std::log10(1 + (f / fc) * (f / fc));
    EXPECT_NEAR(cone->roll->sensitivity_db, roll->roll->sensitivity_db, 1e-3) << f;
    EXPECT_NEAR(cone->pitch->sensitivity_db, pitch->pitch->sensitivity_db, 1e-3) << f;
    EXPECT_NEAR(RadToDeg(cone->roll->phase_rad), RadToDeg(roll->roll->phase_rad), 0.05) << f;
    EXPECT_NEAR(roll->roll->sensitivity_db, s_true, 2e-3) << f;
  }
}

TEST(RunSimulatedPoint, ResultsConvergeWithTheServoRate) {
  // GIVEN the same cone read by a first-order low-pass, at servo rates of 500 Hz to 4 kHz
  const double f = 2.0, fc = 1.5;
  const double s_true = -10 * std::log10(1 + (f / fc) * (f / fc));
  const double phase_true = -std::atan(f / fc);
  std::vector<double> s_error, phase_error, gain;
  for (const double rate : {500.0, 1000.0, 2000.0, 4000.0}) {
    SimulatedPoint p = Point(ClassicalCone{DegToRad(3.0), f}, "lowpass:fc=1.5");
    p.servo_rate_hz = rate;
    const StatusOr<PointResult> r = RunSimulatedPoint(p);
    ASSERT_TRUE(r.ok()) << rate << ": " << r.status().ToString();
    s_error.push_back(std::fabs(r->roll->sensitivity_db - s_true));
    phase_error.push_back(std::fabs(r->roll->phase_rad - phase_true));
    gain.push_back(r->roll->tracking_gain);
    std::printf("%g Hz: S error %.3g dB, phase error %.3g deg, tracking gain %.6f\n", rate,
                s_error.back(), RadToDeg(phase_error.back()), r->roll->tracking_gain);
  }
  // THEN S converges to the analytic response at second order in the step (the device's
  // first-order-hold discretisation: 4.6e-4 dB at 500 Hz, 1.2e-4 dB at the twin's 1 kHz), the
  // phase is exact at every rate, and the servo's tracking gain converges (at first order)
  for (size_t i = 1; i < s_error.size(); ++i) {
    EXPECT_LT(s_error[i], s_error[i - 1] / 3.0) << i;
    EXPECT_LT(RadToDeg(phase_error[i]), 1e-4) << i;
  }
  for (size_t i = 2; i < gain.size(); ++i) {
    EXPECT_LT(std::fabs(gain[i] - gain[i - 1]), 0.7 * std::fabs(gain[i - 1] - gain[i - 2])) << i;
  }
}

}  // namespace
}  // namespace conelab::rig
