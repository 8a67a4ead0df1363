// FNV-1a 64: a short, stable digest of bytes (not cryptographic) for identifying content — the
// same bytes, the same digest, on every machine.
#pragma once

#include <cstdint>
#include <cstdio>
#include <string>
#include <string_view>

namespace conelab {

inline uint64_t Fnv1a64(std::string_view bytes) {
  uint64_t h = 14695981039346656037ULL;
  for (const char ch : bytes) {
    h ^= static_cast<unsigned char>(ch);
    h *= 1099511628211ULL;
  }
  return h;
}

// The digest as 16 lower-case hex digits.
inline std::string Fnv1a64Hex(std::string_view bytes) {
  char text[20];
  std::snprintf(text, sizeof text, "%016llx", static_cast<unsigned long long>(Fnv1a64(bytes)));
  return text;
}

}  // namespace conelab
