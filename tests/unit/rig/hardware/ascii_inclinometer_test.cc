// The ASCII-line inclinometer driver over a pseudo-terminal, a scripted device on the other
// side: continuous output started by a command, a banner ignored, and a polled device asked
// for each reading.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <poll.h>
#include <stdlib.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <thread>

#include "core/math/units.h"
#include "rig/hardware/ascii_inclinometer.h"

namespace conelab::rig {
namespace {

double Now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// Prints a banner, then on "F\r\n" a line every 10 ms (50 of them); answers each "R\r\n" with one.
class TextDevice {
 public:
  TextDevice() {
    master_ = posix_openpt(O_RDWR | O_NOCTTY);
    grantpt(master_);
    unlockpt(master_);
    path_ = ptsname(master_);
    thread_ = std::thread([this] { Run(); });
  }
  ~TextDevice() {
    stop_ = true;
    thread_.join();
    close(master_);
  }
  const std::string& path() const { return path_; }

 private:
  void Send(const std::string& s) { (void)!write(master_, s.data(), s.size()); }
  void Run() {
    std::string in;
    bool streaming = false, banner = false;
    int sent = 0;
    while (!stop_) {
      pollfd p{master_, POLLIN, 0};
      if (poll(&p, 1, 10) == 1) {
        char buf[64];
        const ssize_t n = read(master_, buf, sizeof buf);
        if (n > 0) in.append(buf, static_cast<size_t>(n));
      }
      for (size_t end; (end = in.find("\r\n")) != std::string::npos; in.erase(0, end + 2)) {
        const std::string command = in.substr(0, end);
        if (command == "F") streaming = true;
        if (command == "R") Send("X=-00.250,Y=+03.125\r\n");
      }
      if (!banner) {
        Send("TextDevice 1.0 ready\r\n");
        banner = true;
      }
      if (streaming && sent < 50) {
        Send("X=+01.234,Y=-00.567\r\n");
        ++sent;
      }
    }
  }
  int master_ = -1;
  std::string path_;
  std::thread thread_;
  std::atomic<bool> stop_{false};
};

AsciiInclinometerOptions For(const TextDevice& d) {
  AsciiInclinometerOptions o;
  o.common.port = d.path();
  o.common.clock = Now;
  o.common.device = "text inclinometer";
  o.common.silence_s = 0.4;
  o.format.pattern = R"(^X=([-+][0-9.]+),Y=([-+][0-9.]+)$)";
  return o;
}

TEST(AsciiInclinometer, ContinuousOutputStartedByACommand) {
  TextDevice device;
  AsciiInclinometerOptions o = For(device);
  o.start = "F\r\n";
  o.stop = "f\r\n";
  AsciiInclinometer inclinometer(o);
  ASSERT_TRUE(inclinometer.BringUp().ok());
  std::vector<TiltReading> readings;
  Status s;
  const double start = Now();
  while (Now() - start < 5.0 && (s = inclinometer.Read(&readings)).ok()) {
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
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
  TextDevice device;
  AsciiInclinometerOptions o = For(device);
  o.poll = "R\r\n";
  o.poll_rate_hz = 50;
  AsciiInclinometer inclinometer(o);
  ASSERT_TRUE(inclinometer.BringUp().ok());
  std::vector<TiltReading> readings;
  const double start = Now();
  while (Now() - start < 1.0) {
    ASSERT_TRUE(inclinometer.Read(&readings).ok());
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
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
