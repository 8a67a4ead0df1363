// A BW-VG-class inclinometer on a serial port (rig/hardware/serial_inclinometer.h): Activate sets
// its automatic output to the configured rate (0x0C, acknowledged by 0x8C), its 0x84 frames are
// the readings (X pitch, Y roll), Deactivate returns it to answer-only mode. Bad checksums,
// impossible lengths, skipped bytes and frames whose digits are no angle are counted.
#pragma once

#include <string>

#include "rig/hardware/bwvg.h"
#include "rig/hardware/serial_inclinometer.h"

namespace conelab::rig {

struct BwvgInclinometerOptions {
  std::string port;
  SerialSettings serial;
  bwvg::FrameFormat format;
  uint32_t address = 0;
  double rate_hz = 100.0;     // the automatic output rate: a rate code of the device
  double latency_s = 0.0;
  double silence_s = 0.5;
  double roll_sign = 1.0, pitch_sign = 1.0;
  std::string device = "bw-vg (serial)";
  std::function<double()> clock;
};

class BwvgInclinometer final : public SerialInclinometer {
 public:
  explicit BwvgInclinometer(BwvgInclinometerOptions options);
  const bwvg::ParserCounters& counters() const { return parser_.counters(); }
  int64_t bad_angles() const { return bad_angles_; }

 private:
  Status ValidateProtocol() const override;
  Status StartOutput(SerialPort& port) override;
  Status StopOutput(SerialPort& port) override;
  void Decode(std::string_view bytes, std::vector<std::array<double, 2>>* pitch_roll_deg) override;
  std::string Unreadable() const override;
  double ReadingBytes() const override;
  BwvgInclinometerOptions bwvg_;
  bwvg::StreamParser parser_;
  int64_t bad_angles_ = 0;
};

}  // namespace conelab::rig
