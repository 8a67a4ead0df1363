// The configurable ASCII line protocol: the formats seen in inclinometer manuals
// (docs/hardware-sources.md, section E), and what must never become an angle.
#include <gtest/gtest.h>

#include "core/math/units.h"
#include "rig/hardware/ascii_lines.h"

namespace conelab::rig {
namespace {

std::vector<std::array<double, 2>> Parse(const AsciiLineFormat& f, std::string_view bytes, AsciiCounters* counters = nullptr) {
  AsciiLineParser p(f);
  std::vector<std::array<double, 2>> out;
  p.Feed(bytes, &out);
  if (counters != nullptr) *counters = p.counters();
  return out;
}

TEST(AsciiLines, ReadsTheDefaultOneLineFormatAndCountsTheRest) {
  const AsciiLineFormat f;
  ASSERT_TRUE(ValidateAsciiFormat(f).ok());
  AsciiCounters c;
  const auto out = Parse(f, "BEI inclinometer v2.1\r\nX=+01.234,Y=-00.567\r\nF\r\nX=+01.2x4,Y=-00.567\r\nX=-0.5,Y=2\r\nX=1", &c);
  ASSERT_EQ(out.size(), 2u);
  EXPECT_DOUBLE_EQ(out[0][0], 1.234);
  EXPECT_DOUBLE_EQ(out[0][1], -0.567);
  EXPECT_DOUBLE_EQ(out[1][0], -0.5);
  EXPECT_DOUBLE_EQ(out[1][1], 2.0);
  EXPECT_EQ(c.records, 2);
  EXPECT_EQ(c.unmatched, 3);  // the banner, the echo, the garbled digit
}

TEST(AsciiLines, RecordsOverTwoLinesAndOtherUnitsAndOrders) {
  // X and Y on lines of their own, as one device prints them.
  AsciiLineFormat two;
  two.lines_per_record = 2;
  two.pattern = R"(^X=([-+][0-9.]+) Y=([-+][0-9.]+)$)";
  ASSERT_TRUE(ValidateAsciiFormat(two).ok());
  auto out = Parse(two, "X=+00.430\r\nY=-00.084\r\nX=-01.000\r\nY=+02.500\r\n");
  ASSERT_EQ(out.size(), 2u);
  EXPECT_DOUBLE_EQ(out[0][0], 0.430);
  EXPECT_DOUBLE_EQ(out[0][1], -0.084);
  EXPECT_DOUBLE_EQ(out[1][1], 2.5);
  // Roll first, in milliradians, LF only.
  AsciiLineFormat mrad;
  mrad.terminator = "\n";
  mrad.pattern = R"(^R:([-+0-9.]+) P:([-+0-9.]+)$)";
  mrad.roll_group = 1;
  mrad.pitch_group = 2;
  mrad.scale = RadToDeg(1e-3);
  ASSERT_TRUE(ValidateAsciiFormat(mrad).ok());
  out = Parse(mrad, "R:10 P:-20\n");
  ASSERT_EQ(out.size(), 1u);
  EXPECT_NEAR(out[0][0], RadToDeg(-20e-3), 1e-12);
  EXPECT_NEAR(out[0][1], RadToDeg(10e-3), 1e-12);
}

TEST(AsciiLines, OverlongNoiseIsDroppedAndFramingRecovers) {
  AsciiLineFormat f;
  f.max_line = 32;
  AsciiCounters c;
  const auto out = Parse(f, std::string(500, 'z') + "\r\nX=1,Y=2\r\n", &c);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(c.too_long, 1);
  // Byte at a time: the same.
  AsciiLineParser p(f);
  std::vector<std::array<double, 2>> bytewise;
  for (const char ch : std::string("X=3,Y=4\r\nX=5,Y=6\r\n")) p.Feed(std::string_view(&ch, 1), &bytewise);
  ASSERT_EQ(bytewise.size(), 2u);
  EXPECT_DOUBLE_EQ(bytewise[1][1], 6.0);
  // An overlong line whose terminator arrives split between two reads ends where it ends (found
  // by the fuzzer: the next record was lost with it).
  AsciiLineParser split(f);
  std::vector<std::array<double, 2>> after;
  split.Feed(std::string(40, 'z') + "\r", &after);
  split.Feed("\nX=7,Y=8\r\n", &after);
  ASSERT_EQ(after.size(), 1u);
  EXPECT_DOUBLE_EQ(after[0][0], 7.0);
}

TEST(AsciiLines, BadFormatsAreRefusedNamingTheField) {
  AsciiLineFormat f;
  f.pattern = "([0-9";
  EXPECT_NE(ValidateAsciiFormat(f).message().find("does not compile"), std::string::npos);
  f = AsciiLineFormat();
  f.roll_group = 3;
  EXPECT_NE(ValidateAsciiFormat(f).message().find("roll_group must name one of the pattern's 2 groups"), std::string::npos);
  f = AsciiLineFormat();
  f.terminator = "";
  EXPECT_EQ(ValidateAsciiFormat(f).code(), StatusCode::kInvalidArgument);
  f = AsciiLineFormat();
  f.scale = 0;
  EXPECT_EQ(ValidateAsciiFormat(f).code(), StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace conelab::rig
