#include "storage/trace_codec.h"

#include <zlib.h>

#include <cstdint>
#include <cstring>

namespace conelab::storage {
namespace {

constexpr char kMagic[4] = {'C', 'L', 'T', '1'};
constexpr uint32_t kMaxCells = 1u << 26;  // 64 M doubles: far beyond any chunk we write

void PutU32(std::string* out, uint32_t v) {
  for (unsigned i = 0; i < 4; ++i) out->push_back(static_cast<char>((v >> (8 * i)) & 0xff));
}
uint32_t GetU32(const std::string& s, size_t at) {
  uint32_t v = 0;
  for (size_t i = 0; i < 4; ++i) v |= static_cast<uint32_t>(static_cast<unsigned char>(s[at + i])) << (8 * i);
  return v;
}

}  // namespace

std::string EncodeTraceChunk(const TraceChunk& chunk) {
  const size_t n = static_cast<size_t>(chunk.samples), c = static_cast<size_t>(chunk.columns);
  // Columnar, then byte planes.
  std::string plain(n * c * 8, '\0');
  for (size_t col = 0; col < c; ++col) {
    for (size_t row = 0; row < n; ++row) {
      uint64_t bits;
      std::memcpy(&bits, &chunk.row_major[row * c + col], 8);
      const size_t cell = col * n + row;
      for (size_t b = 0; b < 8; ++b) {
        plain[b * n * c + cell] = static_cast<char>((bits >> (8 * b)) & 0xff);
      }
    }
  }
  uLongf size = compressBound(static_cast<uLong>(plain.size()));
  std::string out(kMagic, 4);
  PutU32(&out, static_cast<uint32_t>(c));
  PutU32(&out, static_cast<uint32_t>(n));
  const size_t header = out.size();
  out.resize(header + size);
  compress2(reinterpret_cast<Bytef*>(&out[header]), &size,
            reinterpret_cast<const Bytef*>(plain.data()), static_cast<uLong>(plain.size()), 6);
  out.resize(header + size);
  return out;
}

StatusOr<TraceChunk> DecodeTraceChunk(const std::string& blob) {
  if (blob.size() < 12 || std::memcmp(blob.data(), kMagic, 4) != 0) {
    return Status(StatusCode::kDataLoss, "trace chunk: bad header");
  }
  const uint32_t c = GetU32(blob, 4), n = GetU32(blob, 8);
  if (c == 0 || n == 0 || static_cast<uint64_t>(c) * n > kMaxCells) {
    return Status(StatusCode::kDataLoss, "trace chunk: implausible size");
  }
  // Deflate expands at most ~1032:1: a header claiming more than the data can hold is refused
  // before anything is allocated for it (found by the fuzzer: a 20-byte BLOB asked for 400 MB).
  constexpr uint64_t kMaxDeflateRatio = 1032;
  if (static_cast<uint64_t>(c) * n * 8 > (blob.size() - 12) * kMaxDeflateRatio + 64) {
    return Status(StatusCode::kDataLoss, "trace chunk: sizes inconsistent with its data");
  }
  std::string plain(static_cast<size_t>(c) * n * 8, '\0');
  uLongf size = static_cast<uLongf>(plain.size());
  uLong consumed = static_cast<uLong>(blob.size() - 12);
  const int rc = uncompress2(reinterpret_cast<Bytef*>(plain.data()), &size,
                             reinterpret_cast<const Bytef*>(blob.data() + 12), &consumed);
  if (rc != Z_OK || size != plain.size()) {
    return Status(StatusCode::kDataLoss, "trace chunk: corrupt data");
  }
  // Bytes after the compressed data are not part of a chunk this codec wrote.
  if (consumed != blob.size() - 12) {
    return Status(StatusCode::kDataLoss, "trace chunk: " + std::to_string(blob.size() - 12 - consumed) +
                                             " bytes after its data");
  }
  TraceChunk chunk;
  chunk.columns = static_cast<int>(c);
  chunk.samples = static_cast<int>(n);
  chunk.row_major.resize(static_cast<size_t>(c) * n);
  const size_t cells = static_cast<size_t>(c) * n;
  for (size_t col = 0; col < c; ++col) {
    for (size_t row = 0; row < n; ++row) {
      const size_t cell = col * n + row;
      uint64_t bits = 0;
      for (size_t b = 0; b < 8; ++b) {
        bits |= static_cast<uint64_t>(static_cast<unsigned char>(plain[b * cells + cell])) << (8 * b);
      }
      std::memcpy(&chunk.row_major[row * c + col], &bits, 8);
    }
  }
  return chunk;
}

}  // namespace conelab::storage
