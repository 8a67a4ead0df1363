// Reading protobuf messages from JSON files with protobuf's own JSON mapping: one schema for
// files, the API and storage. Unknown fields are errors (a misspelt field must not be ignored).
#pragma once

#include <string>
#include <string_view>

#include <google/protobuf/message.h>

#include "core/common/status.h"

namespace conelab {

// Parses `json` into `message`. On failure INVALID_ARGUMENT "<what>: line L[, column C]: ...":
// the position of a syntax error, or the line of the field protobuf's parser names.
Status ParseJsonMessage(std::string_view json, std::string_view what,
                        google::protobuf::Message* message);

// Reads a whole file; NOT_FOUND when it cannot be read.
StatusOr<std::string> ReadTextFile(const std::string& path);

// Prefixes a validation error that names a field path ("points[3].freq_hz ...") with the line
// of that field in `json`: "<what>: line L: points[3].freq_hz ...". Other errors get "<what>: ".
Status LocateFieldError(const Status& error, std::string_view json, std::string_view what);

// Reads the file at `path` and parses it; NOT_FOUND when the file cannot be read.
Status ReadJsonMessageFile(const std::string& path, google::protobuf::Message* message);

// The message as pretty-printed JSON (field names as in the .proto, zero values included).
std::string MessageToJson(const google::protobuf::Message& message);

}  // namespace conelab
