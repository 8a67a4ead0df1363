// Reading protobuf messages from JSON files with protobuf's own JSON mapping: one schema for
// files, the API and storage. Unknown fields are errors (a misspelt field must not be ignored).
#pragma once

#include <string>
#include <string_view>

#include <google/protobuf/message.h>

#include "core/common/status.h"

namespace conelab {

// Parses `json` into `message`. On failure INVALID_ARGUMENT "<what>: <parser message>", with the
// line and column of the offending text when the parser reports a position.
Status ParseJsonMessage(std::string_view json, std::string_view what,
                        google::protobuf::Message* message);

// Reads the file at `path` and parses it; NOT_FOUND when the file cannot be read.
Status ReadJsonMessageFile(const std::string& path, google::protobuf::Message* message);

// The message as pretty-printed JSON (field names as in the .proto, zero values included).
std::string MessageToJson(const google::protobuf::Message& message);

}  // namespace conelab
