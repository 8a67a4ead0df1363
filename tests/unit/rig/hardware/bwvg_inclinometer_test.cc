// The BW-VG inclinometer driver over a pseudo-terminal, a scripted device on the other side:
// the output rate set and acknowledged, angle frames read as tilt (roll = Y, pitch = X) with
// noise and broken frames between them counted, and a device that falls silent.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <poll.h>
#include <stdlib.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <thread>

#include "core/math/units.h"
#include "rig/hardware/bwvg_inclinometer.h"

namespace conelab::rig {
namespace {

double Now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// A device on the master side of a pty: acknowledges the rate command, then sends `frames`
// angle frames at 100 Hz (X = -2.5, Y = 1.25 deg), a burst of noise and a corrupted frame after
// every tenth, and then nothing.
class ScriptedDevice {
 public:
  explicit ScriptedDevice(int frames) {
    master_ = posix_openpt(O_RDWR | O_NOCTTY);
    grantpt(master_);
    unlockpt(master_);
    path_ = ptsname(master_);
    thread_ = std::thread([this, frames] { Run(frames); });
  }
  ~ScriptedDevice() {
    stop_ = true;
    thread_.join();
    close(master_);
  }
  const std::string& path() const { return path_; }
  int sent() const { return sent_; }

 private:
  void Run(int frames) {
    const bwvg::FrameFormat f;
    bwvg::StreamParser commands(f);
    bool streaming = false;
    while (!stop_) {
      pollfd p{master_, POLLIN, 0};
      if (poll(&p, 1, 10) == 1) {
        char buf[64];
        const ssize_t n = read(master_, buf, sizeof buf);
        if (n > 0) commands.Feed(std::string_view(buf, static_cast<size_t>(n)));
        while (std::optional<bwvg::Frame> c = commands.Next()) {
          if (c->command == bwvg::kSetOutputRate) {
            const std::string ack = bwvg::EncodeFrame(f, 0, bwvg::kSetOutputRateReply, std::string(1, '\0'));
            (void)!write(master_, ack.data(), ack.size());
            streaming = c->data == std::string(1, '\x06');  // 100 Hz
          }
        }
      }
      if (streaming && sent_ < frames) {
        std::string out = bwvg::EncodeFrame(f, 0, bwvg::kAnglesReply,
                                            *bwvg::EncodeAngle(-2.5, 3) + *bwvg::EncodeAngle(1.25, 3) + *bwvg::EncodeAngle(0, 3));
        if (++sent_ % 10 == 0) {
          std::string broken = out;
          broken[5] ^= 0x10;
          out += std::string("\x00\x77\xff\x12", 4) + broken;
        }
        (void)!write(master_, out.data(), out.size());
      }
    }
  }
  int master_ = -1;
  std::string path_;
  std::thread thread_;
  std::atomic<bool> stop_{false};
  std::atomic<int> sent_{0};
};

TEST(BwvgInclinometer, ReadsTiltAndCountsWhatItCannotRead) {
  ScriptedDevice device(50);
  BwvgInclinometerOptions o;
  o.port = device.path();
  o.clock = Now;
  o.latency_s = 0.02;
  o.silence_s = 0.3;
  BwvgInclinometer inclinometer(o);
  ASSERT_TRUE(inclinometer.BringUp().ok());
  std::vector<TiltReading> readings;
  Status s;
  const double start = Now();
  while (Now() - start < 5.0 && (s = inclinometer.Read(&readings)).ok()) {
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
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
