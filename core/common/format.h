// Formatting values for messages: "%.9g", enough to tell values apart, short enough to read.
#pragma once

#include <string>
#include <string_view>

namespace conelab {

std::string FormatNumber(double value);
// The same digits, never above `value`: for "at most X" (a rounded-up bound would be refused).
std::string FormatNumberDown(double value);
// `value` with `decimals` (0 to 12) decimals, locale-free, a zero never "-0.00": for tables and
// reports a person reads.
std::string FormatFixed(double value, int decimals);

// A value echoed into a message, quoted and cut to `max_bytes` (at a UTF-8 boundary) with its
// full size named: a refused 4 MB field never comes back whole in an error.
std::string QuoteForMessage(std::string_view text, size_t max_bytes = 64);
// A message from elsewhere (a parser's, a peer's): its first `head` and last `tail` bytes around
// "... (N bytes) ..." when longer than both, so the reason given after a huge value survives.
std::string ElideForMessage(std::string_view text, size_t head, size_t tail);

}  // namespace conelab
