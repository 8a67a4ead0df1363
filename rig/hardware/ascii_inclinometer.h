// An inclinometer that prints its angles as text lines (rig/hardware/ascii_lines.h) on a serial
// port (rig/hardware/serial_inclinometer.h): `start` is sent at Activate (e.g. "F\r\n" for
// continuous output) and `stop` at Deactivate; with `poll` set, the driver asks for each reading
// (at most `poll_rate_hz` times a second) and the device answers with one record.
#pragma once

#include <string>

#include "rig/hardware/ascii_lines.h"
#include "rig/hardware/serial_inclinometer.h"

namespace conelab::rig {

struct AsciiInclinometerOptions {
  SerialInclinometerOptions common;
  AsciiLineFormat format;
  std::string start, stop, poll;
  double poll_rate_hz = 0.0;  // with `poll`: how often it is sent
};

class AsciiInclinometer final : public SerialInclinometer {
 public:
  explicit AsciiInclinometer(AsciiInclinometerOptions options);
  const AsciiCounters& counters() const { return parser_.counters(); }

 private:
  Status ValidateProtocol() const override;
  Status StartOutput(SerialPort& port) override;
  Status StopOutput(SerialPort& port) override;
  Status BeforeRead(SerialPort& port) override;
  void Decode(std::string_view bytes, std::vector<std::array<double, 2>>* pitch_roll_deg) override;
  std::string Unreadable() const override;
  double ReadingBytes() const override { return 24.0; }  // a typical "X=+01.234,Y=-00.567\r\n"
  AsciiInclinometerOptions ascii_;
  AsciiLineParser parser_;
  double next_poll_s_ = 0.0;
};

}  // namespace conelab::rig
