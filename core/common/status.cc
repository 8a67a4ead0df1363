#include "core/common/status.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "core/common/format.h"

namespace conelab {
namespace internal {

void DemandFailed(const char* condition, const char* file, int line) {
  std::fprintf(stderr, "conelab: invariant violated: %s at %s:%d\n", condition, file, line);
  std::abort();
}

}  // namespace internal

std::string_view StatusCodeName(StatusCode code) {
  switch (code) {
    case StatusCode::kOk: return "OK";
    case StatusCode::kCancelled: return "CANCELLED";
    case StatusCode::kUnknown: return "UNKNOWN";
    case StatusCode::kInvalidArgument: return "INVALID_ARGUMENT";
    case StatusCode::kDeadlineExceeded: return "DEADLINE_EXCEEDED";
    case StatusCode::kNotFound: return "NOT_FOUND";
    case StatusCode::kAlreadyExists: return "ALREADY_EXISTS";
    case StatusCode::kPermissionDenied: return "PERMISSION_DENIED";
    case StatusCode::kResourceExhausted: return "RESOURCE_EXHAUSTED";
    case StatusCode::kFailedPrecondition: return "FAILED_PRECONDITION";
    case StatusCode::kAborted: return "ABORTED";
    case StatusCode::kOutOfRange: return "OUT_OF_RANGE";
    case StatusCode::kUnimplemented: return "UNIMPLEMENTED";
    case StatusCode::kInternal: return "INTERNAL";
    case StatusCode::kUnavailable: return "UNAVAILABLE";
    case StatusCode::kDataLoss: return "DATA_LOSS";
    case StatusCode::kUnauthenticated: return "UNAUTHENTICATED";
  }
  return "UNKNOWN";
}

std::string Status::ToString() const {
  if (ok()) return "OK";
  std::string out(StatusCodeName(code_));
  out += ": ";
  out += message_;
  return out;
}

Status Status::WithPrefix(std::string_view prefix) const {
  if (ok()) return *this;
  std::string message(prefix);
  message += ": ";
  message += message_;
  return Status(code_, std::move(message));
}

}  // namespace conelab

namespace conelab {

std::string FormatNumber(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.9g", value);
  return buffer;
}

std::string FormatFixed(double value, int decimals) {
  char format[16];
  std::snprintf(format, sizeof format, "%%.%df", std::clamp(decimals, 0, 12));
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, format, value);
  std::string text = buffer;
  if (text[0] == '-' && text.find_first_not_of("-0.") == std::string::npos) text.erase(0, 1);
  return text;
}

std::string FormatNumberDown(double value) {
  std::string text = FormatNumber(value);
  if (!std::isfinite(value)) return text;
  // %.9g rounds to nearest: step down one unit in the last printed digit until it is not above.
  double printed = std::strtod(text.c_str(), nullptr);
  const double unit = std::pow(10.0, std::floor(std::log10(std::fabs(value))) - 8.0);
  for (int k = 1; printed > value && k <= 2; ++k) {
    text = FormatNumber(value - k * unit * 0.5);
    printed = std::strtod(text.c_str(), nullptr);
  }
  return text;
}

namespace {

// The first `max_bytes` of `text` at a UTF-8 boundary, and whether it was cut.
std::string_view Cut(std::string_view text, size_t max_bytes) {
  if (text.size() <= max_bytes) return text;
  size_t cut = max_bytes;
  while (cut > 0 && (static_cast<unsigned char>(text[cut]) & 0xC0) == 0x80) --cut;
  return text.substr(0, cut);
}

}  // namespace

std::string QuoteForMessage(std::string_view text, size_t max_bytes) {
  if (text.size() <= max_bytes) return "'" + std::string(text) + "'";
  return "'" + std::string(Cut(text, max_bytes)) + "...' (" + std::to_string(text.size()) +
         " bytes)";
}

std::string ElideForMessage(std::string_view text, size_t head, size_t tail) {
  if (text.size() <= head + tail + 32) return std::string(text);
  size_t from = text.size() - tail;  // the tail starts at a UTF-8 boundary
  while (from < text.size() && (static_cast<unsigned char>(text[from]) & 0xC0) == 0x80) ++from;
  return std::string(Cut(text, head)) + " ... (" + std::to_string(text.size()) + " bytes) ... " +
         std::string(text.substr(from));
}

}  // namespace conelab
