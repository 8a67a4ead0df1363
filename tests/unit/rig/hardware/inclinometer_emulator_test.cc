// The emulated BW-VG inclinometer read by the BW-VG driver over its pseudo-terminal: the
// readings of the twin's device model on a classical cone, in the device's frames; and its
// injected faults as the driver sees them.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <thread>

#include "core/math/units.h"
#include "rig/hardware/bwvg_inclinometer.h"
#include "rig/hardware/emu/inclinometer_emulator.h"
#include "tests/unit/rig/hardware/pty_device.h"

namespace conelab::rig {
namespace {

using testing::Now;
using testing::ReadFor;

std::unique_ptr<InclinometerEmulator> Emulate(std::optional<MotionSpec> motion, std::vector<std::string> faults = {}) {
  InclinometerEmulatorOptions o;
  o.device = "ideal";
  o.motion = motion;
  for (const std::string& f : faults) o.faults.push_back(*ParseInclinometerFault(f));
  StatusOr<std::unique_ptr<InclinometerEmulator>> e = InclinometerEmulator::Start(o);
  EXPECT_TRUE(e.ok()) << e.status().ToString();
  return e.ok() ? *std::move(e) : nullptr;
}

BwvgInclinometerOptions DriverFor(const InclinometerEmulator& e) {
  BwvgInclinometerOptions o;
  o.port = e.path();
  o.clock = Now;
  o.rate_hz = 100;
  o.silence_s = 0.3;
  return o;
}

TEST(InclinometerEmulator, SendsTheDeviceModelsTiltOnAConeInItsFrames) {
  // GIVEN an ideal device riding a classical cone of 2 deg at 0.5 Hz
  std::unique_ptr<InclinometerEmulator> e = Emulate(ClassicalCone{DegToRad(2.0), 0.5, false});
  ASSERT_NE(e, nullptr);
  BwvgInclinometer inclinometer(DriverFor(*e));
  ASSERT_TRUE(inclinometer.BringUp().ok());
  std::vector<TiltReading> readings;
  ASSERT_TRUE(ReadFor(inclinometer, 2.0, &readings).ok());
  // THEN about 100 readings a second arrive, and each one's tilt is the cone's half-angle (a
  // classical cone tilts the sensor by it at every instant), to the frame's 0.01 deg
  EXPECT_NEAR(static_cast<double>(readings.size()), 200.0, 30.0);
  double roll_min = 1e9, roll_max = -1e9;
  for (const TiltReading& r : readings) {
    const double tilt = RadToDeg(std::acos(std::cos(r.roll_rad) * std::cos(r.pitch_rad)));
    EXPECT_NEAR(tilt, 2.0, 0.015);
    roll_min = std::min(roll_min, RadToDeg(r.roll_rad));
    roll_max = std::max(roll_max, RadToDeg(r.roll_rad));
  }
  // and the roll swings through the cone (over a whole period of 2 s)
  EXPECT_LT(roll_min, -1.9);
  EXPECT_GT(roll_max, 1.9);
  EXPECT_EQ(inclinometer.counters().bad_checksum, 0);
  EXPECT_TRUE(inclinometer.Deactivate().ok());
}

TEST(InclinometerEmulator, CorruptedFramesAndNoiseAreCountedAndAStallIsUnavailable) {
  std::unique_ptr<InclinometerEmulator> e = Emulate(std::nullopt, {"corrupt@0", "noise@0", "stall@1.5"});
  ASSERT_NE(e, nullptr);
  BwvgInclinometer inclinometer(DriverFor(*e));
  ASSERT_TRUE(inclinometer.BringUp().ok());
  std::vector<TiltReading> readings;
  const Status s = ReadFor(inclinometer, 4.0, &readings);
  // Every reading the driver gives is the level device's (0, 0): none misread from a broken frame.
  EXPECT_GT(readings.size(), 50u);
  for (const TiltReading& r : readings) {
    EXPECT_EQ(r.roll_rad, 0.0);
    EXPECT_EQ(r.pitch_rad, 0.0);
  }
  EXPECT_GT(inclinometer.counters().bad_checksum, 0);
  EXPECT_GT(inclinometer.counters().bytes_skipped, 0);
  EXPECT_EQ(s.code(), StatusCode::kUnavailable);
  EXPECT_NE(s.message().find("no angle frame for"), std::string::npos) << s.message();
}

TEST(InclinometerEmulator, ADisconnectedDeviceFailsTheDriver) {
  std::unique_ptr<InclinometerEmulator> e = Emulate(std::nullopt, {"disconnect@0.5"});
  ASSERT_NE(e, nullptr);
  BwvgInclinometer inclinometer(DriverFor(*e));
  ASSERT_TRUE(inclinometer.BringUp().ok());
  std::vector<TiltReading> readings;
  const Status s = ReadFor(inclinometer, 3.0, &readings);
  EXPECT_EQ(s.code(), StatusCode::kUnavailable) << s.ToString();
  EXPECT_EQ(inclinometer.state(), LifecycleState::kFault);
}

TEST(InclinometerEmulator, FaultsAreParsedWithTheirKinds) {
  EXPECT_EQ(ParseInclinometerFault("drop@2")->kind, InclinometerFaultKind::kDrop);
  EXPECT_EQ(ParseInclinometerFault("melt@2").status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(ParseInclinometerFault("drop").status().code(), StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace conelab::rig
