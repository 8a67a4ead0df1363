// Inclinometers that print their angles as text lines ("X=+01.234,Y=-00.567\r\n", "X=+00.430\r\n"
// then "Y=-00.084\r\n", ...): a configurable line protocol. A record is one or more lines ending
// in the terminator; a regular expression with two capture groups takes the pitch and the roll
// from it, in the device's unit times `scale` to degrees. Lines that do not match (a start-up
// banner, an echoed command, an error reply) and over-long lines are counted, never read as
// angles. Pure functions over bytes; no I/O.
#pragma once

#include <array>
#include <cstdint>
#include <regex>
#include <string>
#include <string_view>
#include <vector>

#include "core/common/status.h"

namespace conelab::rig {

struct AsciiLineFormat {
  std::string terminator = "\r\n";
  int lines_per_record = 1;  // records that span lines are joined with a space before matching
  // Two groups: the pitch's and the roll's number (which is which: pitch_group, roll_group).
  std::string pattern = R"(^X=([-+]?[0-9]+(?:\.[0-9]+)?),Y=([-+]?[0-9]+(?:\.[0-9]+)?)$)";
  int pitch_group = 1;
  int roll_group = 2;
  double scale = 1.0;       // to degrees (mrad: 0.057295779513)
  size_t max_line = 256;    // a longer line is noise
};
// INVALID_ARGUMENT naming the field (a pattern that does not compile, groups it lacks, ...).
Status ValidateAsciiFormat(const AsciiLineFormat& format);

struct AsciiCounters {
  int64_t records = 0;        // read as angles
  int64_t unmatched = 0;      // records the pattern did not match (banners, echoes, garble)
  int64_t too_long = 0;       // lines longer than max_line (dropped)
};

class AsciiLineParser {
 public:
  // Requires ValidateAsciiFormat(format).ok().
  explicit AsciiLineParser(AsciiLineFormat format);
  // Appends (pitch, roll) [deg] for every whole record in the bytes fed so far.
  void Feed(std::string_view bytes, std::vector<std::array<double, 2>>* pitch_roll_deg);
  const AsciiCounters& counters() const { return counters_; }

 private:
  void Record(const std::string& text, std::vector<std::array<double, 2>>* out);
  AsciiLineFormat format_;
  std::regex pattern_;
  std::string partial_;
  std::vector<std::string> lines_;
  bool overlong_ = false;
  AsciiCounters counters_;
};

}  // namespace conelab::rig
