#include "rig/hardware/bwvg_inclinometer.h"

#include <chrono>
#include <cmath>

#include "core/common/format.h"
#include "core/math/units.h"

namespace conelab::rig {

BwvgInclinometer::BwvgInclinometer(BwvgInclinometerOptions options)
    : options_(std::move(options)), parser_(options_.format) {}

Status BwvgInclinometer::OnConfigure() {
  CONELAB_RETURN_IF_ERROR(bwvg::ValidateFormat(options_.format));
  if (!options_.clock) return InvalidArgument("inclinometer: a clock is required");
  if (!bwvg::RateCode(options_.rate_hz) || options_.rate_hz <= 0.0) {
    return InvalidArgument("inclinometer rate_hz must be one the device offers (5, 10, 20, 25, 50, 100, 200, 500), got " +
                           FormatNumber(options_.rate_hz));
  }
  StatusOr<SerialPort> port = SerialPort::Open(options_.port, options_.serial);
  if (!port.ok()) return port.status();
  port_.emplace(*std::move(port));
  return Status::Ok();
}

Status BwvgInclinometer::SetRate(double rate_hz) {
  const std::string code(1, static_cast<char>(*bwvg::RateCode(rate_hz)));
  CONELAB_RETURN_IF_ERROR(port_->Write(bwvg::EncodeFrame(options_.format, options_.address, bwvg::kSetOutputRate, code)));
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(1);
  while (std::chrono::steady_clock::now() < deadline) {
    StatusOr<std::string> bytes = port_->Read(0.05);
    if (!bytes.ok()) return bytes.status();
    parser_.Feed(*bytes);
    while (std::optional<bwvg::Frame> f = parser_.Next()) {
      if (f->command != bwvg::kSetOutputRateReply) continue;
      if (f->data.size() == 1 && f->data[0] == 0) return Status::Ok();
      return Status(StatusCode::kFailedPrecondition, "inclinometer on " + options_.port + " refused output rate " +
                                                         FormatNumber(rate_hz) + " Hz");
    }
  }
  return Status(StatusCode::kUnavailable, "inclinometer on " + options_.port + ": no answer to the output-rate command within 1 s");
}

Status BwvgInclinometer::OnActivate() {
  CONELAB_RETURN_IF_ERROR(SetRate(options_.rate_hz));
  last_frame_t_ = options_.clock();
  return Status::Ok();
}

Status BwvgInclinometer::OnDeactivate() {
  // Back to answer-only: the device stops streaming at the rig.
  const std::string zero(1, '\0');
  return port_->Write(bwvg::EncodeFrame(options_.format, options_.address, bwvg::kSetOutputRate, zero));
}

Status BwvgInclinometer::Read(std::vector<TiltReading>* out) {
  CONELAB_RETURN_IF_ERROR(RequireActive("inclinometer read"));
  StatusOr<std::string> bytes = port_->Read(0.0);
  if (!bytes.ok()) {
    EnterFault();
    return bytes.status();
  }
  const double now = options_.clock();
  parser_.Feed(*bytes);
  while (std::optional<bwvg::Frame> f = parser_.Next()) {
    if (f->command != bwvg::kAnglesReply) continue;
    StatusOr<std::array<double, 3>> angles = bwvg::AnglesOf(*f, options_.format);
    if (!angles.ok()) {
      ++bad_angles_;  // a frame whose checksum passed but whose digits are no angle
      continue;
    }
    TiltReading r;
    r.t_s = now - options_.latency_s;
    r.roll_rad = options_.roll_sign * DegToRad((*angles)[1]);
    r.pitch_rad = options_.pitch_sign * DegToRad((*angles)[0]);
    out->push_back(r);
    last_frame_t_ = now;
  }
  if (now - last_frame_t_ > options_.silence_s) {
    EnterFault();
    return Status(StatusCode::kUnavailable, "inclinometer on " + options_.port + ": no angle frame for " +
                                                FormatNumber(now - last_frame_t_) + " s (" +
                                                std::to_string(counters().bad_checksum) + " bad checksums, " +
                                                std::to_string(counters().bytes_skipped) + " bytes skipped)");
  }
  return Status::Ok();
}

double BwvgInclinometer::stamp_u_s() const {
  // A frame of ~14 bytes at the line rate (10 bits a byte), and the wait for the next Read
  // (the servo cycle, 1 ms): rectangular, u = width / sqrt(12).
  const double frame_s = 14.0 * 10.0 / options_.serial.baud;
  return std::max(frame_s, 1e-3) / std::sqrt(12.0);
}

}  // namespace conelab::rig
