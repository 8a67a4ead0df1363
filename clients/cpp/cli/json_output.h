// The CLI's output value: every command builds one JSON value (nlohmann::ordered_json, so keys
// print in the order they were set) and main() prints it either as one JSON object on a line
// (--json) or as aligned "key: value" text. Building the whole value before printing is what
// guarantees that stdout never holds a partial object.
#pragma once

#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

namespace conelab::cli {

using JsonValue = nlohmann::ordered_json;
using JsonArray = JsonValue::array_t;

// Compact JSON. Fails (returns false, `error` names the key path) on a non-finite number: a NaN
// never reaches the output (JSON has none; nlohmann would print null).
bool ToJson(const JsonValue& value, std::string* out, std::string* error);
// Human-readable "key: value" lines (nested objects indented, keys aligned per object).
std::string ToText(const JsonValue& value);
// The member `key` of an object (nullptr when absent or not an object).
const JsonValue* Member(const JsonValue& value, std::string_view key);

JsonValue NumberArray(const double* values, int count);

}  // namespace conelab::cli
