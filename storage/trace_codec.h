// Trace chunks as compressed columnar BLOBs: a chunk holds `samples` rows of `columns` doubles,
// stored column by column, byte-shuffled (all first bytes, then all second bytes, ...: slowly
// varying signals then compress well) and deflated with zlib.
//
// Format: "CLT1" | uint32 columns | uint32 samples | zlib(shuffle(columnar doubles)), little
// endian. Decoding checks every size and never reads past the input.
#pragma once

#include <string>
#include <vector>

#include "core/common/status.h"

namespace conelab::storage {

struct TraceChunk {
  int columns = 0;
  int samples = 0;
  std::vector<double> row_major;  // samples x columns
};

// Encodes row-major data (samples x columns).
std::string EncodeTraceChunk(const TraceChunk& chunk);
// DATA_LOSS for a malformed or truncated BLOB.
StatusOr<TraceChunk> DecodeTraceChunk(const std::string& blob);

}  // namespace conelab::storage
