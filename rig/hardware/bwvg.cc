#include "rig/hardware/bwvg.h"

#include <cmath>

namespace conelab::rig::bwvg {
namespace {

constexpr size_t kMaxFrame = 64;  // LEN of the longest frame these devices send, with margin

size_t MinLength(const FrameFormat& f) { return 1 + static_cast<size_t>(f.address_bytes) + 1 + 1; }  // LEN ADDR CMD CS

unsigned char Checksum(std::string_view from_len_to_data) {
  unsigned sum = 0;
  for (const char c : from_len_to_data) sum += static_cast<unsigned char>(c);
  return static_cast<unsigned char>(sum & 0xFF);
}

}  // namespace

Status ValidateFormat(const FrameFormat& format) {
  if (format.address_bytes != 1 && format.address_bytes != 2 && format.address_bytes != 4) {
    return InvalidArgument("inclinometer: address_bytes must be 1, 2 or 4, got " + std::to_string(format.address_bytes));
  }
  if (format.angle_bytes != 3 && format.angle_bytes != 4) {
    return InvalidArgument("inclinometer: angle_bytes must be 3 (SXXX.YY) or 4 (SXXX.YYY0), got " +
                           std::to_string(format.angle_bytes));
  }
  return Status::Ok();
}

std::string EncodeFrame(const FrameFormat& format, uint32_t address, unsigned char command, std::string_view data) {
  std::string body;
  body.push_back(static_cast<char>(MinLength(format) + data.size()));
  for (int b = format.address_bytes - 1; b >= 0; --b) body.push_back(static_cast<char>((address >> (8 * b)) & 0xFF));
  body.push_back(static_cast<char>(command));
  body.append(data);
  std::string frame(1, static_cast<char>(kHeader));
  frame += body;
  frame.push_back(static_cast<char>(Checksum(body)));
  return frame;
}

double AngleResolution(int angle_bytes) { return angle_bytes == 4 ? 0.001 : 0.01; }

StatusOr<std::string> EncodeAngle(double angle_deg, int angle_bytes) {
  const int decimals = angle_bytes == 4 ? 3 : 2;
  const double scale = std::pow(10.0, decimals);
  const long long counts = std::llround(std::abs(angle_deg) * scale);
  if (!std::isfinite(angle_deg) || counts > 999 * static_cast<long long>(scale) + static_cast<long long>(scale) - 1) {
    return InvalidArgument("inclinometer: angle " + std::to_string(angle_deg) + " deg is beyond the frame's +-999 deg");
  }
  // Digits: sign, 3 integer, `decimals` fraction, padded with 0 to fill the bytes.
  std::string digits(static_cast<size_t>(2 * angle_bytes), '0');
  digits[0] = angle_deg < 0 && counts > 0 ? '1' : '0';
  long long v = counts;
  for (int k = 3 + decimals; k >= 1; --k) {
    digits[static_cast<size_t>(k)] = static_cast<char>('0' + v % 10);
    v /= 10;
  }
  std::string out;
  for (size_t k = 0; k < digits.size(); k += 2) {
    out.push_back(static_cast<char>(((digits[k] - '0') << 4) | (digits[k + 1] - '0')));
  }
  return out;
}

StatusOr<double> DecodeAngle(std::string_view bytes) {
  if (bytes.size() != 3 && bytes.size() != 4) return Status(StatusCode::kDataLoss, "inclinometer: an angle is 3 or 4 bytes");
  const int decimals = bytes.size() == 4 ? 3 : 2;
  int nibbles[8];
  for (size_t k = 0; k < bytes.size(); ++k) {
    const auto b = static_cast<unsigned char>(bytes[k]);
    nibbles[2 * k] = b >> 4;
    nibbles[2 * k + 1] = b & 0x0F;
  }
  if (nibbles[0] > 1) return Status(StatusCode::kDataLoss, "inclinometer: sign nibble " + std::to_string(nibbles[0]) + " is not 0 or 1");
  long long counts = 0;
  for (int k = 1; k <= 3 + decimals; ++k) {
    if (nibbles[k] > 9) return Status(StatusCode::kDataLoss, "inclinometer: BCD nibble " + std::to_string(nibbles[k]) + " is no digit");
    counts = counts * 10 + nibbles[k];
  }
  const double v = static_cast<double>(counts) / std::pow(10.0, decimals);
  return nibbles[0] == 1 ? -v : v;
}

std::optional<unsigned char> RateCode(double rate_hz) {
  for (unsigned char code = 0; code <= 8; ++code) {
    if (RateOfCode(code) == rate_hz) return code;
  }
  return std::nullopt;
}

double RateOfCode(unsigned char code) {
  static constexpr double kRates[] = {0, 5, 10, 20, 25, 50, 100, 200, 500};
  return code <= 8 ? kRates[code] : -1.0;
}

StatusOr<std::array<double, 3>> AnglesOf(const Frame& frame, const FrameFormat& format) {
  if (frame.command != kAnglesReply) {
    return Status(StatusCode::kDataLoss, "inclinometer: frame 0x" + std::to_string(frame.command) + " is not an angle reply");
  }
  const size_t width = static_cast<size_t>(format.angle_bytes);
  if (frame.data.size() != 3 * width) {
    return Status(StatusCode::kDataLoss, "inclinometer: an angle reply carries " + std::to_string(3 * width) +
                                             " bytes, this one " + std::to_string(frame.data.size()));
  }
  std::array<double, 3> out{};
  for (size_t i = 0; i < 3; ++i) {
    StatusOr<double> a = DecodeAngle(std::string_view(frame.data).substr(i * width, width));
    if (!a.ok()) return a.status();
    out[i] = *a;
  }
  return out;
}

void StreamParser::Feed(std::string_view bytes) { buffer_.append(bytes); }

std::optional<Frame> StreamParser::Next() {
  const size_t min = MinLength(format_);
  while (true) {
    // Look for a header; what comes before it is noise.
    const size_t header = buffer_.find(static_cast<char>(kHeader));
    if (header == std::string::npos) {
      counters_.bytes_skipped += static_cast<int64_t>(buffer_.size());
      buffer_.clear();
      return std::nullopt;
    }
    if (header > 0) {
      counters_.bytes_skipped += static_cast<int64_t>(header);
      buffer_.erase(0, header);
    }
    if (buffer_.size() < 2) return std::nullopt;
    const size_t len = static_cast<unsigned char>(buffer_[1]);
    if (len < min || len > kMaxFrame) {
      ++counters_.bad_length;
      ++counters_.bytes_skipped;
      buffer_.erase(0, 1);
      continue;
    }
    if (buffer_.size() < 1 + len) return std::nullopt;  // a frame still arriving
    const std::string_view body = std::string_view(buffer_).substr(1, len - 1);  // LEN .. last data byte
    if (Checksum(body) != static_cast<unsigned char>(buffer_[len])) {
      ++counters_.bad_checksum;
      ++counters_.bytes_skipped;
      buffer_.erase(0, 1);  // resync from the next byte: the real frame may start inside this one
      continue;
    }
    Frame f;
    size_t k = 2;
    for (int b = 0; b < format_.address_bytes; ++b) f.address = (f.address << 8) | static_cast<unsigned char>(buffer_[k++]);
    f.command = static_cast<unsigned char>(buffer_[k++]);
    f.data = buffer_.substr(k, len - k);
    buffer_.erase(0, 1 + len);
    ++counters_.frames;
    return f;
  }
}

}  // namespace conelab::rig::bwvg
