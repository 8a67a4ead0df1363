// Stops from every phase of a motion stay inside the actuators' limits, and what the submission
// check accepts runs without tripping the command guard.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>

#include "core/kinematics/envelope.h"
#include "core/kinematics/stewart_kinematics.h"
#include "core/math/rotation.h"
#include "core/math/units.h"
#include "rig/twin/simulated_rig.h"
#include "rig/point_runner.h"

namespace conelab::rig {
namespace {

constexpr double kGuardTolerance = 1.02;  // the runner's own (CommandLimits::kGuardTolerance)

struct StopRun {
  Status status;
  double max_speed_m_s = 0.0;
  double max_acceleration_m_s2 = 0.0;
  double max_leg_m = 0.0;
  double min_leg_m = 1e9;
  double final_command_tilt_rad = 1.0;
};

// Runs `spec` on a fresh twin and asks it to stop once the rig's clock reaches `stop_at_s`;
// records the largest speed and acceleration of the leg commands actually sent.
StopRun RunAndStop(const TestPointSpec& spec, double stop_at_s,
                   const StewartGeometry& geometry = DefaultGeometry()) {
  StewartTwinConfig config;
  config.geometry = geometry;
  config.device = *ParseDeviceProfile("ideal");
  config.device_warmup_s = 0.0;
  SimulatedStewartRig rig(config);
  const double dt = rig.platform().servo_period_s();
  std::atomic<bool> stop{false};
  PointObserver observer;
  observer.stop = &stop;
  StopRun out;
  LegVector last_legs = InverseKinematics(rig.platform().geometry(), rig.platform().geometry().HomePose());
  LegVector last_rate = LegVector::Zero();
  double last_command_tilt_rad = 1.0;
  observer.on_cycle = [&](const CycleSample& c) {
    last_command_tilt_rad = TiltAngle(c.commanded.q_BP);
    const LegVector rate = (c.commanded_legs_m - last_legs) / dt;
    out.max_acceleration_m_s2 =
        std::max(out.max_acceleration_m_s2, ((rate - last_rate) / dt).cwiseAbs().maxCoeff());
    out.max_speed_m_s = std::max(out.max_speed_m_s, rate.cwiseAbs().maxCoeff());
    out.max_leg_m = std::max(out.max_leg_m, c.commanded_legs_m.maxCoeff());
    out.min_leg_m = std::min(out.min_leg_m, c.commanded_legs_m.minCoeff());
    last_rate = rate;
    last_legs = c.commanded_legs_m;
    if (c.t_s >= stop_at_s) stop.store(true);
  };
  const StatusOr<PointResult> r = RunStewartPoint(rig.platform(), rig.inclinometer(), spec, &observer);
  out.status = r.status();
  out.final_command_tilt_rad = last_command_tilt_rad;
  return out;
}

// The largest amplitude whose whole command plan passes the submission check.
double EdgeAmplitude(const TestPointSpec& base, double hi_rad,
                     const StewartGeometry& geometry = DefaultGeometry()) {
  double lo = 0.0, hi = hi_rad;
  for (int k = 0; k < 24; ++k) {
    TestPointSpec trial = base;
    const double mid = 0.5 * (lo + hi);
    trial.motion = WithAmplitude(base.motion, mid);
    (CheckStewartCommands(geometry, trial, 1e-3).ok() ? lo : hi) = mid;
  }
  return lo;
}

TEST(StopSafety, StopsFromEveryPhaseStayInsideTheLimits) {
  // GIVEN cones across the paper's band at the presets' automatic angle (10 deg, or 95 % of the
  // envelope) and at the very edge of what the submission check accepts
  const StewartGeometry g = DefaultGeometry();
  const Eigen::Vector3d pivot(0.0, 0.0, 0.1);
  int runs = 0;
  for (const double f_hz : {0.1, 0.5, 0.8, 1.0, 1.2, 1.5, 2.0, 3.0, 4.0}) {
    const double envelope = CapabilityEnvelope(g, ClassicalCone{0.0, f_hz}, pivot).max_amplitude_rad;
    TestPointSpec spec;
    spec.motion = ClassicalCone{0.0, f_hz};
    spec.pivot_P = pivot;
    spec.periods = 2;
    const double automatic = std::min(DegToRad(10.0), 0.95 * envelope);
    const double edge = EdgeAmplitude(spec, 1.2 * envelope);
    for (const double amplitude : {automatic, edge}) {
      spec.motion = ClassicalCone{amplitude, f_hz};
      ASSERT_TRUE(CheckStewartCommands(g, spec, 1e-3).ok()) << f_hz << " Hz";
      const Timeline t = TimelineOf(spec);
      const double hold_end_s = t.window_start_s + t.window_s + t.tail_s;
      std::vector<double> stops;
      for (const double u : {0.1, 0.3, 0.5, 0.7, 0.9}) stops.push_back(u * t.ramp_s);  // ramp-in
      stops.push_back(t.window_start_s + 0.37 * t.window_s);                         // steady
      for (const double u : {0.1, 0.3, 0.5, 0.7, 0.9}) stops.push_back(hold_end_s + u * t.ramp_s);
      for (const double stop_at_s : stops) {
        // WHEN the run is stopped there
        const StopRun r = RunAndStop(spec, stop_at_s);
        ++runs;
        // THEN it ends as a stop, not a fault: every command was inside the limits, and the
        // platform is home
        const std::string where = std::to_string(f_hz) + " Hz, " +
                                  std::to_string(RadToDeg(amplitude)) + " deg, stop at " +
                                  std::to_string(stop_at_s) + " s: " + r.status.ToString();
        EXPECT_TRUE(r.status.code() == StatusCode::kCancelled || r.status.ok()) << where;
        EXPECT_LE(r.max_speed_m_s, kGuardTolerance * g.leg_speed_max_m_s) << where;
        EXPECT_LE(r.max_acceleration_m_s2, kGuardTolerance * g.leg_acceleration_max_m_s2) << where;
        EXPECT_LE(r.max_leg_m, g.leg_max_m) << where;
        EXPECT_GE(r.min_leg_m, g.leg_min_m) << where;
        EXPECT_LT(r.final_command_tilt_rad, 1e-6) << where;
      }
    }
  }
  EXPECT_EQ(runs, 9 * 2 * 11);
}

TEST(StopSafety, AStopNearARampStaysInsideAnAccelerationLimitThatBindsAtLowFrequency) {
  // GIVEN a platform whose legs may accelerate at only 0.5 m/s^2, so that acceleration binds at
  // 0.5 Hz, and a cone at the edge of what the submission check accepts: there a stop's ramp
  // (the plan's envelope times a decay) asks for up to ~10 % more acceleration than the plan
  StewartGeometry g = DefaultGeometry();
  g.leg_acceleration_max_m_s2 = 0.5;
  TestPointSpec spec;
  spec.motion = ClassicalCone{0.0, 0.5};
  spec.periods = 1;
  const double envelope = CapabilityEnvelope(g, spec.motion, spec.pivot_P).max_amplitude_rad;
  spec.motion = ClassicalCone{EdgeAmplitude(spec, 1.2 * envelope, g), 0.5};
  const Timeline t = TimelineOf(spec);
  for (const double stop_at_s : {0.3, 0.6, 1.0, 1.2, 1.5, 1.8, t.window_start_s + 0.5,
                                 t.total_s - t.ramp_s + 0.4, t.total_s - t.ramp_s + 1.0}) {
    // WHEN it is stopped there
    const StopRun r = RunAndStop(spec, stop_at_s, g);
    // THEN the stop is a stop (the limited tracker takes over where the ramp would ask too
    // much), inside the limits, and ends at home
    const std::string where = "stop at " + std::to_string(stop_at_s) + " s: " + r.status.ToString();
    EXPECT_TRUE(r.status.code() == StatusCode::kCancelled || r.status.ok()) << where;
    EXPECT_LE(r.max_acceleration_m_s2, kGuardTolerance * g.leg_acceleration_max_m_s2) << where;
    EXPECT_LE(r.max_speed_m_s, kGuardTolerance * g.leg_speed_max_m_s) << where;
    EXPECT_LT(r.final_command_tilt_rad, 1e-6) << where;
  }
}

TEST(StopSafety, TheEdgeOfTheSubmissionCheckRunsWithoutTrippingTheGuard) {
  // GIVEN the largest accepted amplitude at low frequency (stroke-limited: the spline's overshoot
  // matters there) and at 4 Hz (speed-limited)
  for (const double f_hz : {0.1, 4.0}) {
    TestPointSpec spec;
    spec.motion = ClassicalCone{0.0, f_hz};
    spec.periods = 1;
    const double envelope =
        CapabilityEnvelope(DefaultGeometry(), spec.motion, spec.pivot_P).max_amplitude_rad;
    const double edge = EdgeAmplitude(spec, 1.2 * envelope);
    spec.motion = ClassicalCone{edge, f_hz};
    // WHEN it runs to the end
    const StopRun r = RunAndStop(spec, 1e9);
    // THEN the guard never trips
    EXPECT_TRUE(r.status.ok()) << f_hz << " Hz: " << r.status.ToString();
    // ... and just beyond the edge the check refuses it, naming the limit
    spec.motion = ClassicalCone{edge * 1.001, f_hz};
    const Status beyond = CheckStewartCommands(DefaultGeometry(), spec, 1e-3);
    EXPECT_EQ(beyond.code(), StatusCode::kOutOfRange) << f_hz;
    EXPECT_NE(beyond.message().find("command limit: leg"), std::string::npos) << beyond.message();
  }
}

}  // namespace
}  // namespace conelab::rig
