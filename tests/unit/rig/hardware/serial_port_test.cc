// The serial port over a pseudo-terminal (as the inclinometer emulator offers one): its settings
// checked, bytes both ways, bounded reads, and a hang-up as a failed port.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <poll.h>
#include <stdlib.h>
#include <unistd.h>

#include "rig/hardware/serial_port.h"

namespace conelab::rig {
namespace {

// The master side of a new pseudo-terminal, and the path of its slave.
struct Pty {
  Pty() {
    master = posix_openpt(O_RDWR | O_NOCTTY);
    if (master >= 0 && grantpt(master) == 0 && unlockpt(master) == 0) path = ptsname(master);
  }
  ~Pty() {
    if (master >= 0) close(master);
  }
  std::string ReadMaster() {
    pollfd p{master, POLLIN, 0};
    std::string out;
    while (poll(&p, 1, 500) == 1) {
      char buf[256];
      const ssize_t n = read(master, buf, sizeof buf);
      if (n <= 0) break;
      out.append(buf, static_cast<size_t>(n));
      if (out.size() >= 5) break;
    }
    return out;
  }
  int master = -1;
  std::string path;
};

TEST(SerialPort, SettingsAreCheckedAndNamed) {
  EXPECT_TRUE(ValidateSerialSettings({}).ok());
  EXPECT_TRUE(ValidateSerialSettings({115200, 7, 'E', 2}).ok());
  EXPECT_NE(ValidateSerialSettings({9601, 8, 'N', 1}).message().find("baud must be one of"), std::string::npos);
  EXPECT_EQ(ValidateSerialSettings({9600, 9, 'N', 1}).code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(ValidateSerialSettings({9600, 8, 'X', 1}).code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(ValidateSerialSettings({9600, 8, 'N', 3}).code(), StatusCode::kInvalidArgument);
  const StatusOr<SerialPort> none = SerialPort::Open("/dev/conelab-no-such-port", {});
  EXPECT_EQ(none.status().code(), StatusCode::kUnavailable);
  EXPECT_NE(none.status().message().find("/dev/conelab-no-such-port"), std::string::npos);
  EXPECT_EQ(SerialPort::Open("/dev/null", {}).status().code(), StatusCode::kUnavailable);  // no terminal
}

TEST(SerialPort, CarriesRawBytesBothWaysAndReadsAreBounded) {
  Pty pty;
  ASSERT_FALSE(pty.path.empty());
  StatusOr<SerialPort> port = SerialPort::Open(pty.path, {115200, 8, 'E', 1});
  ASSERT_TRUE(port.ok()) << port.status().ToString();
  // Nothing waiting: a read returns empty when its time is up.
  StatusOr<std::string> nothing = port->Read(0.05);
  ASSERT_TRUE(nothing.ok());
  EXPECT_TRUE(nothing->empty());
  // Raw: 0x77 frames with CR, LF, 0x00 and 0xFF pass unchanged.
  const std::string frame("\x77\x04\x00\x04\x08\r\n\xff", 8);
  ASSERT_EQ(write(pty.master, frame.data(), frame.size()), static_cast<ssize_t>(frame.size()));
  std::string got;
  while (got.size() < frame.size()) {
    StatusOr<std::string> part = port->Read(0.5);
    ASSERT_TRUE(part.ok());
    if (part->empty()) break;
    got += *part;
  }
  EXPECT_EQ(got, frame);
  ASSERT_TRUE(port->Write(std::string("\x77\x04\x00\x04\x08", 5)).ok());
  EXPECT_EQ(pty.ReadMaster(), std::string("\x77\x04\x00\x04\x08", 5));
}

TEST(SerialPort, AHangUpFailsThePortForGood) {
  auto pty = std::make_unique<Pty>();
  StatusOr<SerialPort> port = SerialPort::Open(pty->path, {});
  ASSERT_TRUE(port.ok());
  pty.reset();  // the other side goes away
  StatusOr<std::string> r = port->Read(0.5);
  EXPECT_EQ(r.status().code(), StatusCode::kUnavailable);
  EXPECT_NE(r.status().message().find("hung up"), std::string::npos) << r.status().message();
  EXPECT_EQ(port->Write("x").code(), StatusCode::kUnavailable);
}

}  // namespace
}  // namespace conelab::rig
