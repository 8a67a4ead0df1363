// What every inclinometer on a serial line shares, as the rig's Inclinometer (rig/interfaces.h):
// the port opened with its framing, each reading stamped with its receive time on the rig's
// clock less the device's declared latency, the device's pitch and roll mapped to the rig's
// axes with their signs, and a device silent for `silence_s` UNAVAILABLE naming the port. A
// protocol (BW-VG binary frames, text lines) supplies how output starts and stops and how bytes
// become angles; what it cannot read it counts, never returns.
//
// Not thread-safe: the test-point runner's thread drives it.
#pragma once

#include <array>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "rig/hardware/serial_port.h"
#include "rig/interfaces.h"

namespace conelab::rig {

struct SerialInclinometerOptions {
  std::string port;
  SerialSettings serial;
  double latency_s = 0.0;     // the device's declared latency: subtracted from receive times
  double silence_s = 0.5;     // no reading for this long while active: UNAVAILABLE
  double roll_sign = 1.0, pitch_sign = 1.0;
  std::string device;
  std::function<double()> clock;  // the rig's clock [s]; required
};

class SerialInclinometer : public Inclinometer {
 public:
  std::string_view device() const override { return options_.device; }
  Status Read(std::vector<TiltReading>* out) override;
  // A reading waits for the next Read (at the servo rate, 1 ms) and its bytes take their time on
  // the line: the larger, as a rectangular error of its width.
  double stamp_u_s() const override;

 protected:
  explicit SerialInclinometer(SerialInclinometerOptions options) : options_(std::move(options)) {}
  // The protocol's part.
  virtual Status ValidateProtocol() const = 0;
  virtual Status StartOutput(SerialPort& port) = 0;
  virtual Status StopOutput(SerialPort& port) = 0;
  // Called before each read (a polled device is asked here).
  virtual Status BeforeRead(SerialPort& port) {
    (void)port;
    return Status::Ok();
  }
  // Appends (pitch, roll) [deg] for each whole reading in the bytes.
  virtual void Decode(std::string_view bytes, std::vector<std::array<double, 2>>* pitch_roll_deg) = 0;
  // What could not be read, in words, for the silence message.
  virtual std::string Unreadable() const = 0;
  // The bytes one reading takes on the line (for the stamp's uncertainty).
  virtual double ReadingBytes() const = 0;

  const SerialInclinometerOptions& options() const { return options_; }

 private:
  Status OnConfigure() final;
  Status OnActivate() final;
  Status OnDeactivate() final;
  SerialInclinometerOptions options_;
  std::optional<SerialPort> port_;
  double last_reading_t_ = 0.0;
  std::vector<std::array<double, 2>> decoded_;
};

}  // namespace conelab::rig
