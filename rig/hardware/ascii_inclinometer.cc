#include "rig/hardware/ascii_inclinometer.h"

#include "core/common/format.h"

namespace conelab::rig {

AsciiInclinometer::AsciiInclinometer(AsciiInclinometerOptions options)
    : SerialInclinometer(options.common), ascii_(std::move(options)),
      parser_(ValidateAsciiFormat(ascii_.format).ok() ? ascii_.format : AsciiLineFormat()) {}

Status AsciiInclinometer::ValidateProtocol() const {
  CONELAB_RETURN_IF_ERROR(ValidateAsciiFormat(ascii_.format));
  if (!ascii_.poll.empty() && !(ascii_.poll_rate_hz > 0.0 && ascii_.poll_rate_hz <= 1000.0)) {
    return InvalidArgument("inclinometer poll_rate_hz must be in (0, 1000] with a poll string, got " +
                           FormatNumber(ascii_.poll_rate_hz));
  }
  return Status::Ok();
}

Status AsciiInclinometer::StartOutput(SerialPort& port) {
  next_poll_s_ = 0.0;
  return ascii_.start.empty() ? Status::Ok() : port.Write(ascii_.start);
}

Status AsciiInclinometer::StopOutput(SerialPort& port) {
  return ascii_.stop.empty() ? Status::Ok() : port.Write(ascii_.stop);
}

Status AsciiInclinometer::BeforeRead(SerialPort& port) {
  if (ascii_.poll.empty()) return Status::Ok();
  const double now = options().clock();
  if (now < next_poll_s_) return Status::Ok();
  next_poll_s_ = now + 1.0 / ascii_.poll_rate_hz;
  return port.Write(ascii_.poll);
}

void AsciiInclinometer::Decode(std::string_view bytes, std::vector<std::array<double, 2>>* pitch_roll_deg) {
  parser_.Feed(bytes, pitch_roll_deg);
}

std::string AsciiInclinometer::Unreadable() const {
  return std::to_string(counters().unmatched) + " unmatched records, " + std::to_string(counters().too_long) +
         " overlong lines";
}

}  // namespace conelab::rig
