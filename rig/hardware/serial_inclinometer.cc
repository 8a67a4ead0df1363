#include "rig/hardware/serial_inclinometer.h"

#include <algorithm>
#include <cmath>

#include "core/common/format.h"
#include "core/math/units.h"

namespace conelab::rig {

Status SerialInclinometer::OnConfigure() {
  if (!options_.clock) return InvalidArgument("inclinometer: a clock is required");
  CONELAB_RETURN_IF_ERROR(ValidateProtocol());
  StatusOr<SerialPort> port = SerialPort::Open(options_.port, options_.serial);
  if (!port.ok()) return port.status();
  port_.emplace(*std::move(port));
  return Status::Ok();
}

Status SerialInclinometer::OnActivate() {
  CONELAB_RETURN_IF_ERROR(StartOutput(*port_));
  last_reading_t_ = options_.clock();
  return Status::Ok();
}

Status SerialInclinometer::OnDeactivate() { return StopOutput(*port_); }

Status SerialInclinometer::Read(std::vector<TiltReading>* out) {
  CONELAB_RETURN_IF_ERROR(RequireActive("inclinometer read"));
  if (const Status asked = BeforeRead(*port_); !asked.ok()) {
    EnterFault();
    return asked;
  }
  StatusOr<std::string> bytes = port_->Read(0.0);
  if (!bytes.ok()) {
    EnterFault();
    return bytes.status();
  }
  const double now = options_.clock();
  decoded_.clear();
  Decode(*bytes, &decoded_);
  for (const std::array<double, 2>& pitch_roll : decoded_) {
    TiltReading r;
    r.t_s = now - options_.latency_s;
    r.pitch_rad = options_.pitch_sign * DegToRad(pitch_roll[0]);
    r.roll_rad = options_.roll_sign * DegToRad(pitch_roll[1]);
    out->push_back(r);
    last_reading_t_ = now;
  }
  if (now - last_reading_t_ > options_.silence_s) {
    EnterFault();
    return Status(StatusCode::kUnavailable, "inclinometer on " + options_.port + ": no angle frame for " +
                                                FormatNumber(now - last_reading_t_) + " s (" + Unreadable() + ")");
  }
  return Status::Ok();
}

double SerialInclinometer::stamp_u_s() const {
  const double on_line_s = ReadingBytes() * 10.0 / options_.serial.baud;  // 10 bits a byte
  return std::max(on_line_s, 1e-3) / std::sqrt(12.0);
}

}  // namespace conelab::rig
