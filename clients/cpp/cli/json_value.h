// A small ordered JSON value for the CLI's output: every command builds one and main() prints it
// either as one JSON object on a line (--json) or as aligned "key: value" text. Building the whole
// value before printing is what guarantees that stdout never holds a partial object.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <utility>
#include <variant>
#include <vector>

namespace conelab::cli {

class JsonValue {
 public:
  using Array = std::vector<JsonValue>;
  using Object = std::vector<std::pair<std::string, JsonValue>>;

  JsonValue() = default;  // null
  JsonValue(bool b) : rep_(b) {}                       // NOLINT
  JsonValue(double d) : rep_(d) {}                     // NOLINT
  JsonValue(int i) : rep_(static_cast<int64_t>(i)) {}  // NOLINT
  JsonValue(int64_t i) : rep_(i) {}                    // NOLINT
  JsonValue(std::string s) : rep_(std::move(s)) {}     // NOLINT
  JsonValue(const char* s) : rep_(std::string(s)) {}   // NOLINT
  JsonValue(std::string_view s) : rep_(std::string(s)) {}  // NOLINT
  JsonValue(Array a) : rep_(std::move(a)) {}           // NOLINT
  JsonValue(Object o) : rep_(std::move(o)) {}          // NOLINT

  static JsonValue EmptyObject() { return JsonValue(Object{}); }
  // Appends a key to an object value.
  JsonValue& Set(std::string key, JsonValue value);

  // Compact JSON. Fails (returns false, `error` names the key path) on a non-finite number:
  // a NaN never reaches the output.
  bool ToJson(std::string* out, std::string* error) const;
  // Human-readable "key: value" lines (nested objects indented).
  std::string ToText() const;

  const Object* object() const { return std::get_if<Object>(&rep_); }
  bool IsNull() const { return std::holds_alternative<std::monostate>(rep_); }
  const Array* array() const { return std::get_if<Array>(&rep_); }
  // The member `key` of an object (nullptr when absent or not an object).
  const JsonValue* Get(std::string_view key) const;
  // A number (double or integer) or NaN.
  double Number() const;
  const std::string* String() const { return std::get_if<std::string>(&rep_); }

 private:
  bool Write(std::string* out, std::string* error, const std::string& path) const;
  void WriteText(std::string* out, int indent) const;

  std::variant<std::monostate, bool, double, int64_t, std::string, Array, Object> rep_;
};

// Helpers for the common shapes.
JsonValue NumberArray(const double* values, int count);

}  // namespace conelab::cli
