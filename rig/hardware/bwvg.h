// The binary serial protocol of BWSENSING's inclinometers (the BW-VG family and its relatives):
// frames, packed-BCD angles, and a stream parser that counts what it cannot read instead of
// misreading it as an angle. Pure functions over bytes; no I/O (the serial port: serial_port.h).
//
//   frame   0x77 | LEN | ADDR | CMD | DATA… | CS
//           LEN counts the bytes from LEN through CS; CS is the low byte of the sum of LEN, ADDR,
//           CMD and DATA; a reply's CMD is the request's + 0x80.
//   angles  0x04 reads them; the 0x84 reply (also what automatic output sends) carries three
//           angles X (pitch), Y (roll), Z (reserved or heading), each packed BCD: a sign nibble
//           (0 +, 1 -), three integer digits and two decimals (SXXX.YY, 3 bytes) — or three
//           decimals and a pad digit (SXXX.YYY0, 4 bytes) on models that say so.
//   rate    0x0C sets the automatic output rate (code 0: answer only when asked).
// The address and angle widths differ between models: FrameFormat says which (docs/hardware.md,
// docs/hardware-sources.md for the sources and where they disagree).
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "core/common/status.h"

namespace conelab::rig::bwvg {

inline constexpr unsigned char kHeader = 0x77;
inline constexpr unsigned char kReadAngles = 0x04;
inline constexpr unsigned char kAnglesReply = 0x84;
inline constexpr unsigned char kSetOutputRate = 0x0C;
inline constexpr unsigned char kSetOutputRateReply = 0x8C;

struct FrameFormat {
  int address_bytes = 1;  // 1, 2 or 4 (big-endian)
  int angle_bytes = 3;    // 3: SXXX.YY, 4: SXXX.YYY0
};
// OK for the widths above; INVALID_ARGUMENT naming the field otherwise.
Status ValidateFormat(const FrameFormat& format);

// A whole frame with its header, length and checksum.
std::string EncodeFrame(const FrameFormat& format, uint32_t address, unsigned char command, std::string_view data);

// Packed BCD angle [deg]: INVALID_ARGUMENT beyond +-999.99 (or .999), DATA_LOSS for a nibble
// that is no digit or a sign nibble not 0 or 1.
StatusOr<std::string> EncodeAngle(double angle_deg, int angle_bytes);
StatusOr<double> DecodeAngle(std::string_view bytes);
// The resolution of an angle of `angle_bytes` [deg]: 0.01 or 0.001.
double AngleResolution(int angle_bytes);

// The automatic output rate codes: 0 answer-only, 1 5 Hz, 2 10 Hz, 3 20 Hz, 4 25 Hz, 5 50 Hz,
// 6 100 Hz, 7 200 Hz, 8 500 Hz (the VG-class table; another source has 15 Hz for 3).
std::optional<unsigned char> RateCode(double rate_hz);
double RateOfCode(unsigned char code);

struct Frame {
  uint32_t address = 0;
  unsigned char command = 0;
  std::string data;
};

// The three angles of an 0x84 frame [deg]: X, Y, Z. DATA_LOSS when it is another frame, of
// another length, or a BCD digit is not one.
StatusOr<std::array<double, 3>> AnglesOf(const Frame& frame, const FrameFormat& format);

// What the parser could not read, counted.
struct ParserCounters {
  int64_t frames = 0;          // whole frames with a good checksum
  int64_t bad_checksum = 0;    // frames whose checksum did not match (dropped)
  int64_t bad_length = 0;      // a header whose length byte no frame can have
  int64_t bytes_skipped = 0;   // bytes that were not part of a good frame (noise, broken frames)
};

// Bytes in, frames out, in order. A frame is taken only whole and with its checksum right; on
// anything else the parser drops one byte and looks for the next header, so noise between
// frames and a frame cut short cost only themselves.
class StreamParser {
 public:
  explicit StreamParser(FrameFormat format) : format_(format) {}
  void Feed(std::string_view bytes);
  std::optional<Frame> Next();
  const ParserCounters& counters() const { return counters_; }
  // Bytes held that are not yet a whole frame.
  size_t pending() const { return buffer_.size(); }

 private:
  FrameFormat format_;
  std::string buffer_;
  ParserCounters counters_;
};

}  // namespace conelab::rig::bwvg
