#include "rig/hardware/bwvg_inclinometer.h"

#include <chrono>

#include "core/common/format.h"

namespace conelab::rig {
namespace {

SerialInclinometerOptions Common(const BwvgInclinometerOptions& o) {
  return {o.port, o.serial, o.latency_s, o.silence_s, o.roll_sign, o.pitch_sign, o.device, o.clock};
}

}  // namespace

BwvgInclinometer::BwvgInclinometer(BwvgInclinometerOptions options)
    : SerialInclinometer(Common(options)), bwvg_(std::move(options)), parser_(bwvg_.format) {}

Status BwvgInclinometer::ValidateProtocol() const {
  CONELAB_RETURN_IF_ERROR(bwvg::ValidateFormat(bwvg_.format));
  if (!bwvg::RateCode(bwvg_.rate_hz) || bwvg_.rate_hz <= 0.0) {
    return InvalidArgument("inclinometer rate_hz must be one the device offers (5, 10, 20, 25, 50, 100, 200, 500), got " +
                           FormatNumber(bwvg_.rate_hz));
  }
  return Status::Ok();
}

Status BwvgInclinometer::StartOutput(SerialPort& port) {
  const std::string code(1, static_cast<char>(*bwvg::RateCode(bwvg_.rate_hz)));
  CONELAB_RETURN_IF_ERROR(port.Write(bwvg::EncodeFrame(bwvg_.format, bwvg_.address, bwvg::kSetOutputRate, code)));
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(1);
  while (std::chrono::steady_clock::now() < deadline) {
    StatusOr<std::string> bytes = port.Read(0.05);
    if (!bytes.ok()) return bytes.status();
    parser_.Feed(*bytes);
    while (std::optional<bwvg::Frame> f = parser_.Next()) {
      if (f->command != bwvg::kSetOutputRateReply) continue;  // angle frames from before: dropped
      if (f->data.size() == 1 && f->data[0] == 0) return Status::Ok();
      return Status(StatusCode::kFailedPrecondition, "inclinometer on " + bwvg_.port + " refused output rate " +
                                                         FormatNumber(bwvg_.rate_hz) + " Hz");
    }
  }
  return Status(StatusCode::kUnavailable, "inclinometer on " + bwvg_.port + ": no answer to the output-rate command within 1 s");
}

Status BwvgInclinometer::StopOutput(SerialPort& port) {
  // Back to answer-only: the device stops streaming at the rig.
  return port.Write(bwvg::EncodeFrame(bwvg_.format, bwvg_.address, bwvg::kSetOutputRate, std::string(1, '\0')));
}

void BwvgInclinometer::Decode(std::string_view bytes, std::vector<std::array<double, 2>>* pitch_roll_deg) {
  parser_.Feed(bytes);
  while (std::optional<bwvg::Frame> f = parser_.Next()) {
    if (f->command != bwvg::kAnglesReply) continue;
    StatusOr<std::array<double, 3>> angles = bwvg::AnglesOf(*f, bwvg_.format);
    if (!angles.ok()) {
      ++bad_angles_;  // a frame whose checksum passed but whose digits are no angle
      continue;
    }
    pitch_roll_deg->push_back({(*angles)[0], (*angles)[1]});
  }
}

std::string BwvgInclinometer::Unreadable() const {
  return std::to_string(counters().bad_checksum) + " bad checksums, " + std::to_string(counters().bytes_skipped) +
         " bytes skipped";
}

double BwvgInclinometer::ReadingBytes() const {
  return 1.0 + 1 + bwvg_.format.address_bytes + 1 + 3.0 * bwvg_.format.angle_bytes + 1;
}

}  // namespace conelab::rig
