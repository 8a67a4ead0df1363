// The BW-VG binary protocol (rig/hardware/bwvg.h) against frames from the makers' documents
// (docs/hardware-sources.md, section D) and against hostile byte streams.
#include <gtest/gtest.h>

#include <random>

#include "rig/hardware/bwvg.h"

namespace conelab::rig::bwvg {
namespace {

std::string Bytes(std::initializer_list<int> values) {
  std::string out;
  for (const int v : values) out.push_back(static_cast<char>(v));
  return out;
}

TEST(Bwvg, ReadsTheDocumentedFramesAndAngles) {
  // The request to read the angles, as documented: 77 04 00 04 08.
  EXPECT_EQ(EncodeFrame({}, 0, kReadAngles, ""), Bytes({0x77, 0x04, 0x00, 0x04, 0x08}));
  // Documented BCD angles: 10 26 80 = -26.80 deg, 00 33 65 = +33.65 deg.
  EXPECT_DOUBLE_EQ(*DecodeAngle(Bytes({0x10, 0x26, 0x80})), -26.80);
  EXPECT_DOUBLE_EQ(*DecodeAngle(Bytes({0x00, 0x33, 0x65})), 33.65);
  // A documented angle reply, checksum 0x82: -1.54, +14.43, +15.20 deg.
  StreamParser parser({});
  parser.Feed(Bytes({0x77, 0x0D, 0x00, 0x84, 0x10, 0x01, 0x54, 0x00, 0x14, 0x43, 0x00, 0x15, 0x20, 0x82}));
  std::optional<Frame> f = parser.Next();
  ASSERT_TRUE(f.has_value());
  StatusOr<std::array<double, 3>> a = AnglesOf(*f, {});
  ASSERT_TRUE(a.ok()) << a.status().ToString();
  EXPECT_DOUBLE_EQ((*a)[0], -1.54);
  EXPECT_DOUBLE_EQ((*a)[1], 14.43);
  EXPECT_DOUBLE_EQ((*a)[2], 15.20);
  // A 2-byte-address model with 4-byte angles (SXXX.YYY0): X = +2.013, Y = -0.512.
  const FrameFormat wide{2, 4};
  StreamParser wide_parser(wide);
  wide_parser.Feed(Bytes({0x77, 0x11, 0x00, 0x00, 0x84, 0x00, 0x02, 0x01, 0x30, 0x10, 0x00, 0x51, 0x20, 0x00, 0x00,
                          0x00, 0x00, 0x49}));
  f = wide_parser.Next();
  ASSERT_TRUE(f.has_value());
  a = AnglesOf(*f, wide);
  ASSERT_TRUE(a.ok()) << a.status().ToString();
  EXPECT_DOUBLE_EQ((*a)[0], 2.013);
  EXPECT_DOUBLE_EQ((*a)[1], -0.512);
}

TEST(Bwvg, AnglesRoundTripAtTheirResolution) {
  for (const int width : {3, 4}) {
    for (const double v : {0.0, 0.01, -0.01, 12.34, -359.99, 999.99, -0.005}) {
      StatusOr<std::string> bytes = EncodeAngle(v, width);
      ASSERT_TRUE(bytes.ok()) << v;
      EXPECT_NEAR(*DecodeAngle(*bytes), v, AngleResolution(width) / 2 + 1e-12) << v << " width " << width;
    }
  }
  EXPECT_EQ(EncodeAngle(1000.0, 3).status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(DecodeAngle(Bytes({0x20, 0x00, 0x00})).status().code(), StatusCode::kDataLoss);  // sign 2
  EXPECT_EQ(DecodeAngle(Bytes({0x0A, 0x00, 0x00})).status().code(), StatusCode::kDataLoss);  // nibble A
  EXPECT_EQ(*RateCode(100), 6);
  EXPECT_FALSE(RateCode(33).has_value());
  EXPECT_EQ(ValidateFormat({3, 3}).code(), StatusCode::kInvalidArgument);
}

TEST(Bwvg, NoiseBrokenFramesAndBadChecksumsAreCountedNeverReadAsAngles) {
  const FrameFormat format;
  const std::string good = EncodeFrame(format, 0, kAnglesReply, *EncodeAngle(1.25, 3) + *EncodeAngle(-2.5, 3) + *EncodeAngle(0, 3));
  std::string bad = good;
  bad[6] ^= 0x01;  // one bit of an angle: the checksum no longer matches
  const std::string cut = good.substr(0, 7);
  const std::string noise = Bytes({0x00, 0xFF, 0x77, 0x01, 0x12});  // a header with an impossible length
  StreamParser parser(format);
  parser.Feed(noise + good + bad + cut + good);
  std::vector<std::array<double, 3>> angles;
  while (std::optional<Frame> f = parser.Next()) angles.push_back(*AnglesOf(*f, format));
  // THEN exactly the two good frames come out, and the rest is counted
  ASSERT_EQ(angles.size(), 2u);
  for (const auto& a : angles) {
    EXPECT_DOUBLE_EQ(a[0], 1.25);
    EXPECT_DOUBLE_EQ(a[1], -2.5);
  }
  EXPECT_EQ(parser.counters().frames, 2);
  EXPECT_GE(parser.counters().bad_checksum, 1);
  EXPECT_GE(parser.counters().bad_length, 1);
  EXPECT_GT(parser.counters().bytes_skipped, static_cast<int64_t>(noise.size()));
  EXPECT_EQ(parser.pending(), 0u);
}

TEST(Bwvg, ByteAtATimeEqualsAllAtOnceOnARandomStream) {
  const FrameFormat format;
  std::mt19937 rng(7);
  std::string stream;
  for (int k = 0; k < 200; ++k) {
    if (rng() % 3 == 0) stream.push_back(static_cast<char>(rng() % 256));  // noise
    const double x = static_cast<int>(rng() % 20000) / 100.0 - 100.0;
    stream += EncodeFrame(format, 0, kAnglesReply, *EncodeAngle(x, 3) + *EncodeAngle(-x, 3) + *EncodeAngle(0, 3));
  }
  StreamParser whole(format), bytewise(format);
  whole.Feed(stream);
  std::vector<std::string> a, b;
  while (std::optional<Frame> f = whole.Next()) a.push_back(f->data);
  for (const char c : stream) {
    bytewise.Feed(std::string_view(&c, 1));
    while (std::optional<Frame> f = bytewise.Next()) b.push_back(f->data);
  }
  EXPECT_EQ(a, b);
  EXPECT_GE(a.size(), 200u);  // every good frame (noise may by chance form no valid frame)
}

}  // namespace
}  // namespace conelab::rig::bwvg
