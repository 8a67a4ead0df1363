#include <gtest/gtest.h>

#include "core/kinematics/stewart_kinematics.h"
#include "core/math/rotation.h"
#include "core/math/units.h"
#include "rig/fault_injection.h"
#include "rig/simulated_rig.h"
#include "rig/test_point.h"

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
  // Runs a 1 Hz, 8 deg cone and records the commanded legs of every cycle.
  StatusOr<PointResult> Run() {
    TestPointSpec spec;
    spec.motion = ClassicalCone{DegToRad(8.0), 1.0};
    spec.periods = 4;
    PointObserver observer;
    observer.on_cycle = [&](const CycleSample& c) { last_commanded = c.commanded; };
    const StatusOr<PointResult> r = RunStewartPoint(platform, rig.inclinometer(), spec, &observer);
    // After any stop the last command sent is the home pose: ask the twin where it is.
    final_tilt_rad = TiltAngle(rig.true_pose().q_BP);
    return r;
  }
  SimulatedStewartRig rig;
  FaultInjectingPlatform platform;
  Pose last_commanded;
  double final_tilt_rad = 1.0;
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

}  // namespace
}  // namespace conelab::rig
