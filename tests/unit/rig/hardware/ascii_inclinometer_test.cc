// The ASCII-line inclinometer driver over a pseudo-terminal, a scripted device on the other
// side: continuous output started by a command, a banner ignored, and a polled device asked
// for each reading.
#include <gtest/gtest.h>

#include <memory>

#include "core/math/units.h"
#include "rig/hardware/ascii_inclinometer.h"
#include "tests/unit/rig/hardware/pty_device.h"

namespace conelab::rig {
namespace {

using testing::Now;
using testing::PtyDevice;
using testing::ReadFor;

// Prints a banner, then on "F\r\n" a line every ~10 ms (50 of them); answers each "R\r\n" with one.
std::function<std::string(const std::string&)> TextDevice() {
  struct State {
    std::string in;
    bool streaming = false, banner = false;
    int sent = 0;
  };
  auto state = std::make_shared<State>();
  return [state](const std::string& received) {
    std::string out;
    state->in += received;
    for (size_t end; (end = state->in.find("\r\n")) != std::string::npos; state->in.erase(0, end + 2)) {
      const std::string command = state->in.substr(0, end);
      if (command == "F") state->streaming = true;
      if (command == "R") out += "X=-00.250,Y=+03.125\r\n";
    }
    if (!state->banner) {
      out += "TextDevice 1.0 ready\r\n";
      state->banner = true;
    }
    if (state->streaming && state->sent < 50) {
      out += "X=+01.234,Y=-00.567\r\n";
      ++state->sent;
    }
    return out;
  };
}

AsciiInclinometerOptions For(const PtyDevice& d) {
  AsciiInclinometerOptions o;
  o.common.port = d.path();
  o.common.clock = Now;
  o.common.device = "text inclinometer";
  o.common.silence_s = 0.4;
  o.format.pattern = R"(^X=([-+][0-9.]+),Y=([-+][0-9.]+)$)";
  return o;
}

TEST(AsciiInclinometer, ContinuousOutputStartedByACommand) {
  PtyDevice device(TextDevice());
  AsciiInclinometerOptions o = For(device);
  o.start = "F\r\n";
  o.stop = "f\r\n";
  AsciiInclinometer inclinometer(o);
  ASSERT_TRUE(inclinometer.BringUp().ok());
  std::vector<TiltReading> readings;
  const Status s = ReadFor(inclinometer, 5.0, &readings);
  EXPECT_EQ(readings.size(), 50u);
  for (const TiltReading& r : readings) {
    EXPECT_DOUBLE_EQ(r.pitch_rad, DegToRad(1.234));
    EXPECT_DOUBLE_EQ(r.roll_rad, DegToRad(-0.567));
  }
  EXPECT_EQ(inclinometer.counters().unmatched, 1);  // the banner
  EXPECT_EQ(s.code(), StatusCode::kUnavailable);    // and silence after the 50th
  EXPECT_NE(s.message().find("1 unmatched records"), std::string::npos) << s.message();
}

TEST(AsciiInclinometer, APolledDeviceIsAskedForEachReading) {
  PtyDevice device(TextDevice());
  AsciiInclinometerOptions o = For(device);
  o.poll = "R\r\n";
  o.poll_rate_hz = 50;
  AsciiInclinometer inclinometer(o);
  ASSERT_TRUE(inclinometer.BringUp().ok());
  std::vector<TiltReading> readings;
  ASSERT_TRUE(ReadFor(inclinometer, 1.0, &readings).ok());
  // About 50 polls a second, each answered once.
  EXPECT_NEAR(static_cast<double>(readings.size()), 50.0, 8.0);
  ASSERT_FALSE(readings.empty());
  EXPECT_DOUBLE_EQ(readings.back().roll_rad, DegToRad(3.125));
  EXPECT_DOUBLE_EQ(readings.back().pitch_rad, DegToRad(-0.25));
}

TEST(AsciiInclinometer, ABadFormatIsRefusedAtConfigure) {
  AsciiInclinometerOptions o;
  o.common.port = "/dev/null";
  o.common.clock = Now;
  o.format.pattern = "(";
  EXPECT_EQ(AsciiInclinometer(o).Configure().code(), StatusCode::kInvalidArgument);
  o.format = AsciiLineFormat();
  o.poll = "R\r\n";
  EXPECT_EQ(AsciiInclinometer(o).Configure().code(), StatusCode::kInvalidArgument);  // no poll rate
}

}  // namespace
}  // namespace conelab::rig
