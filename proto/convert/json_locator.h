// Where things are in a JSON text: a small, strict JSON scanner that records the line of every
// value by its path ("points[3].freq_hz"), and reports the line and column of a syntax error. It
// lets every error about a campaign or geometry file name the line as well as the field —
// protobuf's JSON parser reports paths but not positions.
#pragma once

#include <map>
#include <optional>
#include <string>
#include <string_view>

namespace conelab {

class JsonLocator {
 public:
  explicit JsonLocator(std::string_view text);

  // Empty when the text is valid JSON; otherwise "line L, column C: what".
  const std::string& syntax_error() const { return syntax_error_; }
  // The 1-based line of the value at `path`, or of its nearest enclosing value that exists.
  std::optional<int> LineOf(std::string_view path) const;

 private:
  std::map<std::string, int, std::less<>> lines_;
  std::string syntax_error_;
};

}  // namespace conelab
