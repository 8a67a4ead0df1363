// The BW-VG inclinometer driver over a pseudo-terminal, a scripted device on the other side:
// the output rate set and acknowledged, angle frames read as tilt (roll = Y, pitch = X) with
// noise and broken frames between them counted, and a device that falls silent.
#include <gtest/gtest.h>

#include <memory>

#include "core/math/units.h"
#include "rig/hardware/bwvg_inclinometer.h"
#include "tests/unit/rig/hardware/pty_device.h"

namespace conelab::rig {
namespace {

using testing::Now;
using testing::PtyDevice;
using testing::ReadFor;

// A device that acknowledges the rate command, then sends `frames` angle frames at ~100 Hz
// (X = -2.5, Y = 1.25 deg), a burst of noise and a corrupted frame after every tenth, and then
// nothing.
std::function<std::string(const std::string&)> ScriptedDevice(int frames) {
  struct State {
    bwvg::StreamParser commands{bwvg::FrameFormat{}};
    bool streaming = false;
    int sent = 0;
  };
  auto state = std::make_shared<State>();
  return [state, frames](const std::string& received) {
    const bwvg::FrameFormat f;
    std::string out;
    state->commands.Feed(received);
    while (std::optional<bwvg::Frame> c = state->commands.Next()) {
      if (c->command != bwvg::kSetOutputRate) continue;
      out += bwvg::EncodeFrame(f, 0, bwvg::kSetOutputRateReply, std::string(1, '\0'));
      state->streaming = c->data == std::string(1, '\x06');  // 100 Hz
    }
    if (state->streaming && state->sent < frames) {
      std::string frame = bwvg::EncodeFrame(f, 0, bwvg::kAnglesReply,
                                            *bwvg::EncodeAngle(-2.5, 3) + *bwvg::EncodeAngle(1.25, 3) + *bwvg::EncodeAngle(0, 3));
      out += frame;
      if (++state->sent % 10 == 0) {
        frame[5] ^= 0x10;
        out += std::string("\x00\x77\xff\x12", 4) + frame;
      }
    }
    return out;
  };
}

TEST(BwvgInclinometer, ReadsTiltAndCountsWhatItCannotRead) {
  PtyDevice device(ScriptedDevice(50));
  BwvgInclinometerOptions o;
  o.port = device.path();
  o.clock = Now;
  o.latency_s = 0.02;
  o.silence_s = 0.3;
  BwvgInclinometer inclinometer(o);
  ASSERT_TRUE(inclinometer.BringUp().ok());
  std::vector<TiltReading> readings;
  const Status s = ReadFor(inclinometer, 5.0, &readings);
  // THEN every frame the device sent came through as its tilt, and nothing else did
  EXPECT_EQ(static_cast<int>(readings.size()), 50);
  for (const TiltReading& r : readings) {
    EXPECT_DOUBLE_EQ(r.roll_rad, DegToRad(1.25));
    EXPECT_DOUBLE_EQ(r.pitch_rad, DegToRad(-2.5));
    EXPECT_LT(r.t_s, Now() - 0.02 + 1e-9);  // receive time less the declared latency
  }
  EXPECT_EQ(inclinometer.counters().bad_checksum, 5);
  EXPECT_GE(inclinometer.counters().bytes_skipped, 5 * (4 + 14));
  // and once it falls silent the driver says so, naming the port
  EXPECT_EQ(s.code(), StatusCode::kUnavailable);
  EXPECT_NE(s.message().find("inclinometer on " + device.path() + ": no angle frame for"), std::string::npos) << s.message();
}

TEST(BwvgInclinometer, ConfigurationIsChecked) {
  BwvgInclinometerOptions o;
  o.port = "/dev/conelab-no-such-port";
  o.clock = Now;
  EXPECT_EQ(BwvgInclinometer(o).Configure().code(), StatusCode::kUnavailable);
  o.rate_hz = 33;
  EXPECT_EQ(BwvgInclinometer(o).Configure().code(), StatusCode::kInvalidArgument);
  o.rate_hz = 100;
  o.format.angle_bytes = 5;
  EXPECT_EQ(BwvgInclinometer(o).Configure().code(), StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace conelab::rig
