// libFuzzer: a trace BLOB as it could come back from a damaged database. Decoding either fails
// with DATA_LOSS or returns exactly columns x samples values; a decoded chunk re-encodes and
// decodes to the same values.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <string>

#include "storage/trace_codec.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string blob(reinterpret_cast<const char*>(data), size);
  const conelab::StatusOr<conelab::storage::TraceChunk> chunk = conelab::storage::DecodeTraceChunk(blob);
  if (!chunk.ok()) return 0;
  if (chunk->row_major.size() != static_cast<size_t>(chunk->columns) * static_cast<size_t>(chunk->samples)) {
    std::abort();
  }
  const conelab::StatusOr<conelab::storage::TraceChunk> again =
      conelab::storage::DecodeTraceChunk(conelab::storage::EncodeTraceChunk(*chunk));
  if (!again.ok() || again->row_major.size() != chunk->row_major.size() ||
      std::memcmp(again->row_major.data(), chunk->row_major.data(),
                  chunk->row_major.size() * sizeof(double)) != 0) {
    std::abort();
  }
  return 0;
}
