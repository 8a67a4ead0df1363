#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "storage/trace_codec.h"

namespace conelab::storage {
namespace {

TEST(TraceCodec, RoundTripsBitForBit) {
  TraceChunk chunk;
  chunk.columns = 4;
  chunk.samples = 1000;
  for (int k = 0; k < 4000; ++k) chunk.row_major.push_back(std::sin(0.01 * k) * 1e-3 + k);
  chunk.row_major[7] = -0.0;
  const StatusOr<TraceChunk> back = DecodeTraceChunk(EncodeTraceChunk(chunk));
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  EXPECT_EQ(back->columns, 4);
  EXPECT_EQ(back->samples, 1000);
  ASSERT_EQ(back->row_major.size(), chunk.row_major.size());
  EXPECT_EQ(std::memcmp(back->row_major.data(), chunk.row_major.data(), 4000 * sizeof(double)), 0);
}

TEST(TraceCodec, ARunOfZerosAtDeflatesBestRatioStillDecodes) {
  TraceChunk zeros;
  zeros.columns = 8;
  zeros.samples = 100000;
  zeros.row_major.assign(800000, 0.0);
  const std::string blob = EncodeTraceChunk(zeros);
  EXPECT_LT(blob.size(), 800000u * 8u / 500u);  // compresses hundreds of times
  EXPECT_TRUE(DecodeTraceChunk(blob).ok());
}

TEST(TraceCodec, RefusesDamagedBlobsWithoutAllocatingForTheirClaims) {
  TraceChunk chunk;
  chunk.columns = 2;
  chunk.samples = 3;
  chunk.row_major = {1, 2, 3, 4, 5, 6};
  std::string blob = EncodeTraceChunk(chunk);
  EXPECT_EQ(DecodeTraceChunk(blob.substr(0, 11)).status().code(), StatusCode::kDataLoss);
  EXPECT_EQ(DecodeTraceChunk(blob.substr(0, blob.size() - 3)).status().code(), StatusCode::kDataLoss);
  std::string wrong_magic = blob;
  wrong_magic[0] = 'X';
  EXPECT_EQ(DecodeTraceChunk(wrong_magic).status().code(), StatusCode::kDataLoss);
  // A header claiming 50 million cells over 8 bytes of data: refused from the sizes alone.
  std::string bomb = blob.substr(0, 20);
  const uint32_t columns = 50, samples = 1000000;
  std::memcpy(&bomb[4], &columns, 4);
  std::memcpy(&bomb[8], &samples, 4);
  const Status s = DecodeTraceChunk(bomb).status();
  EXPECT_EQ(s.code(), StatusCode::kDataLoss);
  EXPECT_NE(s.message().find("inconsistent"), std::string::npos) << s.message();
  // Bytes after the compressed data: not a chunk this codec wrote.
  const Status trailing = DecodeTraceChunk(blob + "xyz").status();
  EXPECT_EQ(trailing.code(), StatusCode::kDataLoss);
  EXPECT_NE(trailing.message().find("3 bytes after its data"), std::string::npos) << trailing.message();
}

}  // namespace
}  // namespace conelab::storage
