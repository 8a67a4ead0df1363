// A BW-VG-class inclinometer on a serial port, as the rig's Inclinometer (rig/interfaces.h):
// Activate sets its automatic output to the configured rate (0x0C, acknowledged by 0x8C),
// Read appends the angle frames that arrived, each stamped with its receive time on the rig's
// clock less the device's declared latency; Deactivate returns it to answer-only mode.
// What the parser could not read is counted (counters()), never returned as an angle; a
// device silent for `silence_s` is UNAVAILABLE naming the port.
//
// Axes: the device's Y is roll and X pitch (its mounting may flip signs: `roll_sign`,
// `pitch_sign`). Angles arrive in degrees at 0.01 deg (or 0.001) resolution.
//
// Not thread-safe: the test-point runner's thread drives it.
#pragma once

#include <functional>
#include <optional>
#include <string>

#include "rig/hardware/bwvg.h"
#include "rig/hardware/serial_port.h"
#include "rig/interfaces.h"

namespace conelab::rig {

struct BwvgInclinometerOptions {
  std::string port;
  SerialSettings serial;
  bwvg::FrameFormat format;
  uint32_t address = 0;
  double rate_hz = 100.0;     // the automatic output rate: a rate code of the device
  double latency_s = 0.0;     // the device's declared latency: subtracted from receive times
  double silence_s = 0.5;     // no frame for this long while active: UNAVAILABLE
  double roll_sign = 1.0, pitch_sign = 1.0;
  std::string device = "bw-vg (serial)";
  std::function<double()> clock;  // the rig's clock [s]; required
};

class BwvgInclinometer final : public Inclinometer {
 public:
  explicit BwvgInclinometer(BwvgInclinometerOptions options);
  std::string_view device() const override { return options_.device; }
  Status Read(std::vector<TiltReading>* out) override;
  // Receive stamps: a frame waits for the next Read (at the servo rate) and the serial line's
  // byte time; the larger is taken as a rectangular error of its width.
  double stamp_u_s() const override;
  const bwvg::ParserCounters& counters() const { return parser_.counters(); }
  int64_t bad_angles() const { return bad_angles_; }

 protected:
  Status OnConfigure() override;
  Status OnActivate() override;
  Status OnDeactivate() override;

 private:
  // Sends the 0x0C rate command and waits for its 0x8C acknowledgement (angle frames that
  // arrive meanwhile are dropped).
  Status SetRate(double rate_hz);
  BwvgInclinometerOptions options_;
  std::optional<SerialPort> port_;
  bwvg::StreamParser parser_;
  double last_frame_t_ = 0.0;
  int64_t bad_angles_ = 0;
};

}  // namespace conelab::rig
