// Where things are in a JSON text: a small, strict JSON scanner that reports the line and column of
// a syntax error and finds the line of a value by its path ("points[3].freq_hz"). It lets every
// error about a campaign or geometry file name the line as well as the field — protobuf's JSON
// parser reports paths but not positions. Nesting is bounded (kMaxJsonDepth), so a hostile file
// can neither exhaust the stack nor make the scan quadratic; a path is looked up by scanning the
// text again, so nothing is recorded for the values nobody asks about.
#pragma once

#include <optional>
#include <string>
#include <string_view>

namespace conelab {

// Deeper than any campaign, geometry or configuration message (they nest a handful of levels).
inline constexpr int kMaxJsonDepth = 64;

class JsonLocator {
 public:
  // `text` must outlive the locator.
  explicit JsonLocator(std::string_view text);

  // Empty when the text is valid JSON; otherwise "line L, column C: what".
  const std::string& syntax_error() const { return syntax_error_; }
  // The 1-based line of the value at `path`, or of its nearest enclosing value that exists
  // (the last one when a key repeats). Nothing when the text is not valid JSON.
  std::optional<int> LineOf(std::string_view path) const;

 private:
  std::string_view text_;
  std::string syntax_error_;
};

}  // namespace conelab
