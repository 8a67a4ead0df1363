// Formatting numbers for messages: "%.9g", enough to tell values apart, short enough to read.
#pragma once

#include <string>

namespace conelab {

std::string FormatNumber(double value);

}  // namespace conelab
