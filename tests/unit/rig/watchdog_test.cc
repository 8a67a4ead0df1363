#include <gtest/gtest.h>

#include "core/kinematics/envelope.h"
#include "core/kinematics/stewart_kinematics.h"
#include "core/math/rotation.h"
#include "core/math/units.h"
#include "rig/twin/fault_injection.h"
#include "rig/twin/simulated_rig.h"
#include "rig/twin/simulation.h"
#include "rig/point_runner.h"

namespace conelab::rig {
namespace {

struct Fixture {
  Fixture() : rig(Config()), platform(&rig.platform()) {}
  static StewartTwinConfig Config() {
    StewartTwinConfig c;
    c.device = *ParseDeviceProfile("ideal");
    c.device_warmup_s = 0.0;
    return c;
  }
  // Runs a cone (default 1 Hz, 8 deg) and records the commanded legs' largest speed and
  // acceleration (backward differences of what was sent).
  StatusOr<PointResult> Run(MotionSpec motion = ClassicalCone{DegToRad(8.0), 1.0}) {
    TestPointSpec spec;
    spec.motion = motion;
    spec.periods = 4;
    PointObserver observer;
    const double dt = rig.platform().servo_period_s();
    observer.on_cycle = [&, dt](const CycleSample& c) {
      last_commanded = c.commanded;
      if (cycles > 0) {
        const LegVector rate = (c.commanded_legs_m - last_legs) / dt;
        if (cycles > 1) max_acceleration = std::max(max_acceleration, ((rate - last_rate) / dt).cwiseAbs().maxCoeff());
        max_speed = std::max(max_speed, rate.cwiseAbs().maxCoeff());
        last_rate = rate;
      }
      last_legs = c.commanded_legs_m;
      ++cycles;
    };
    const StatusOr<PointResult> r = RunStewartPoint(platform, rig.inclinometer(), spec, &observer);
    // After any stop the last command sent is the home pose: ask the twin where it is.
    final_tilt_rad = TiltAngle(rig.true_pose().q_BP);
    return r;
  }
  SimulatedStewartRig rig;
  FaultInjectingPlatform platform;
  Pose last_commanded;
  double final_tilt_rad = 1.0;
  long cycles = 0;
  LegVector last_legs = LegVector::Zero();
  LegVector last_rate = LegVector::Zero();
  double max_speed = 0.0;
  double max_acceleration = 0.0;
};

TEST(Watchdog, NoFaultNoAbort) {
  Fixture f;
  EXPECT_TRUE(f.Run().ok());
}

TEST(Watchdog, TrackingErrorStopsTheMotionAndRampsHome) {
  // GIVEN an encoder that slips by 5 cm on leg 3 two seconds in
  Fixture f;
  f.platform.InjectLegOffset(2, 0.05, 2.0);
  // WHEN the point runs
  const StatusOr<PointResult> r = f.Run();
  // THEN it is aborted naming the leg and the bound, and the platform came home
  EXPECT_EQ(r.status().code(), StatusCode::kAborted);
  EXPECT_NE(r.status().message().find("leg 3 tracking error"), std::string::npos) << r.status().message();
  EXPECT_NE(r.status().message().find("0.03 m"), std::string::npos);
  EXPECT_LT(f.final_tilt_rad, DegToRad(0.01));
}

TEST(Watchdog, AMeasuredLegBeyondItsStrokeStopsTheMotionWhateverTheCommand) {
  // GIVEN a cone at the edge of the stroke (0.5 Hz, 21.7 deg: the legs reach 0.79 m) and an
  // encoder that reads 15 mm long on leg 1 from 1 s on — inside the 30 mm following-error bound
  Fixture f;
  f.platform.InjectLegOffset(0, 0.015, 1.0);
  // WHEN the point runs
  const StatusOr<PointResult> r = f.Run(ClassicalCone{DegToRad(21.7), 0.5});
  // THEN the measured length, checked against the stroke on its own, stops it
  EXPECT_EQ(r.status().code(), StatusCode::kAborted) << r.status().ToString();
  EXPECT_NE(r.status().message().find("leg 1 measured length"), std::string::npos)
      << r.status().message();
  EXPECT_NE(r.status().message().find("outside its stroke"), std::string::npos);
  EXPECT_LT(f.final_tilt_rad, DegToRad(0.01));
}

TEST(Watchdog, LostMeasurementsStopTheMotion) {
  Fixture f;
  f.platform.FailReadsFrom(1.5);
  const StatusOr<PointResult> r = f.Run();
  EXPECT_EQ(r.status().code(), StatusCode::kAborted);
  EXPECT_NE(r.status().message().find("measurements lost"), std::string::npos);
  EXPECT_LT(f.final_tilt_rad, DegToRad(0.01));
}

TEST(Watchdog, FrozenMeasurementsStopTheMotion) {
  Fixture f;
  f.platform.FreezeFrom(1.5);
  const StatusOr<PointResult> r = f.Run();
  EXPECT_EQ(r.status().code(), StatusCode::kAborted);
  EXPECT_NE(r.status().message().find("stopped arriving"), std::string::npos);
  EXPECT_LT(f.final_tilt_rad, DegToRad(0.01));
}

TEST(Watchdog, ForwardKinematicsFailureStopsTheMotion) {
  Fixture f;
  f.platform.CorruptFrom(1.5);
  const StatusOr<PointResult> r = f.Run();
  EXPECT_EQ(r.status().code(), StatusCode::kAborted);
  // Corrupt lengths are caught first as a tracking error or as a lost pose: either stops.
  EXPECT_NE(r.status().message().find("watchdog"), std::string::npos);
  EXPECT_LT(f.final_tilt_rad, DegToRad(0.01));
}

TEST(CommandLimits, ACommandBeyondTheLegSpeedIsNeverSentAndThePlatformRampsHome) {
  // GIVEN a 4 Hz, 12 deg cone: beyond the legs' 0.5 m/s (the envelope allows about 4 deg), run
  // without the submission check
  Fixture f;
  const StewartGeometry& g = f.rig.platform().geometry();
  // WHEN it runs
  const StatusOr<PointResult> r = f.Run(ClassicalCone{DegToRad(12.0), 4.0});
  // THEN it stops naming the limit, no command sent exceeded the legs' speed or acceleration
  // (2 % interpolation tolerance), and the platform came home
  EXPECT_EQ(r.status().code(), StatusCode::kAborted);
  EXPECT_NE(r.status().message().find("command limit"), std::string::npos) << r.status().message();
  EXPECT_LE(f.max_speed, 1.02 * g.leg_speed_max_m_s);
  EXPECT_LE(f.max_acceleration, 1.02 * g.leg_acceleration_max_m_s2);
  EXPECT_LT(f.final_tilt_rad, DegToRad(0.01));
}

TEST(CommandLimits, AConeAtTheEnvelopeRunsWithinTheLimits) {
  // GIVEN the largest cone the capability envelope allows at 4 Hz
  Fixture f;
  const StewartGeometry& g = f.rig.platform().geometry();
  const EnvelopeResult e = CapabilityEnvelope(g, ClassicalCone{0.0, 4.0}, Eigen::Vector3d(0, 0, 0.1));
  // WHEN it runs, THEN no limit trips and the commands stay within them
  const StatusOr<PointResult> r = f.Run(ClassicalCone{e.max_amplitude_rad, 4.0});
  EXPECT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_LE(f.max_speed, 1.02 * g.leg_speed_max_m_s);
  EXPECT_LE(f.max_acceleration, 1.02 * g.leg_acceleration_max_m_s2);
}

TEST(ParsePlatformFault, ReadsKindAndTime) {
  const StatusOr<InjectedPlatformFault> f = ParsePlatformFault("frozen@2.5");
  ASSERT_TRUE(f.ok());
  EXPECT_EQ(f->kind, InjectedPlatformFault::Kind::kFrozen);
  EXPECT_EQ(f->from_t_s, 2.5);
  EXPECT_FALSE(ParsePlatformFault("melted@1").ok());
  EXPECT_FALSE(ParsePlatformFault("frozen").ok());
  EXPECT_FALSE(ParsePlatformFault("frozen@-1").ok());
}

}  // namespace
}  // namespace conelab::rig
