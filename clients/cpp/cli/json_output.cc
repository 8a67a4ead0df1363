#include "clients/cpp/cli/json_output.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>

#include "clients/cpp/cli/text_table.h"

namespace conelab::cli {
namespace {

// The key path of the first non-finite number in `value` ("" when there is none).
bool FindNonFinite(const JsonValue& value, const std::string& path, std::string* where) {
  if (value.is_number_float() && !std::isfinite(value.get<double>())) {
    *where = path;
    return true;
  }
  if (value.is_array()) {
    for (size_t k = 0; k < value.size(); ++k) {
      if (FindNonFinite(value[k], path + "[" + std::to_string(k) + "]", where)) return true;
    }
  } else if (value.is_object()) {
    for (const auto& [key, member] : value.items()) {
      if (FindNonFinite(member, path.empty() ? key : path + "." + key, where)) return true;
    }
  }
  return false;
}

// A double prints in its shortest round-trip form; where that form is a plain integer ("1000",
// not "1e+05") it is printed as one, as the CLI always has: a script reading "servo_rate_hz": 1000
// gets an int, not 1000.0. (nlohmann writes every double with a fraction or an exponent.)
void WholeNumbersAsIntegers(JsonValue* value) {
  if (value->is_number_float()) {
    const double d = value->get<double>();
    char buffer[32];
    const auto printed = std::to_chars(buffer, buffer + sizeof buffer, d);
    const std::string_view text(buffer, static_cast<size_t>(printed.ptr - buffer));
    const bool integral = !text.empty() && text.find_first_not_of("-0123456789") == std::string_view::npos;
    if (integral) *value = static_cast<int64_t>(d);
  } else if (value->is_structured()) {
    for (JsonValue& member : *value) WholeNumbersAsIntegers(&member);
  }
}

std::string Compact(const JsonValue& value) {
  JsonValue printed = value;
  WholeNumbersAsIntegers(&printed);
  // Invalid UTF-8 (a byte string from a device, say) is replaced, never thrown on.
  return printed.dump(-1, ' ', false, JsonValue::error_handler_t::replace);
}

std::string TextNumber(double value) {
  if (value == 0.0) return "0";  // never "-0"
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.10g", value);
  return buffer;
}

// A time key of the JSON ("submitted_unix_s", "unix_s") shows in text as the time it is:
// "submitted (UTC)", "2026-12-23 15:31:03".
constexpr std::string_view kUnixSuffix = "unix_s";
bool IsTimeKey(const std::string& key, const JsonValue& value) {
  return value.is_number() && key.size() >= kUnixSuffix.size() &&
         key.compare(key.size() - kUnixSuffix.size(), kUnixSuffix.size(), kUnixSuffix) == 0;
}
std::string TextKey(const std::string& key, const JsonValue& value) {
  if (!IsTimeKey(key, value)) return key;
  std::string name = key.substr(0, key.size() - kUnixSuffix.size());
  if (!name.empty() && name.back() == '_') name.pop_back();
  return (name.empty() ? "time" : name) + " (UTC)";
}

// A scalar or an array on one line; objects inside arrays as compact JSON.
void AppendInline(const JsonValue& value, std::string* out) {
  if (value.is_number_float()) {
    out->append(TextNumber(value.get<double>()));
  } else if (value.is_string()) {
    out->append(value.get_ref<const std::string&>());
  } else if (value.is_array()) {
    out->push_back('[');
    for (size_t k = 0; k < value.size(); ++k) {
      if (k) out->append(", ");
      AppendInline(value[k], out);
    }
    out->push_back(']');
  } else {
    out->append(Compact(value));
  }
}

void AppendObject(const JsonValue& object, int indent, std::string* out) {
  size_t width = 0;
  for (const auto& [key, value] : object.items()) width = std::max(width, TextKey(key, value).size());
  for (const auto& [key, value] : object.items()) {
    const std::string shown = TextKey(key, value);
    out->append(static_cast<size_t>(indent), ' ');
    out->append(shown);
    if (value.is_object()) {
      out->append(":\n");
      AppendObject(value, indent + 2, out);
      continue;
    }
    out->append(": ");
    out->append(width - shown.size(), ' ');
    if (IsTimeKey(key, value)) {
      out->append(UtcTimeText(value.get<double>()));
    } else {
      AppendInline(value, out);
    }
    out->push_back('\n');
  }
}

}  // namespace

bool ToJson(const JsonValue& value, std::string* out, std::string* error) {
  out->clear();
  std::string where;
  if (FindNonFinite(value, "", &where)) {
    *error = "non-finite value at '" + where + "'";
    return false;
  }
  *out = Compact(value);
  return true;
}

std::string ToText(const JsonValue& value) {
  std::string out;
  if (value.is_object()) {
    AppendObject(value, 0, &out);
  } else {
    AppendInline(value, &out);
  }
  return out;
}

const JsonValue* Member(const JsonValue& value, std::string_view key) {
  if (!value.is_object()) return nullptr;
  const auto it = value.find(key);
  return it == value.end() ? nullptr : &*it;
}

JsonValue NumberArray(const double* values, int count) {
  JsonArray a;
  a.reserve(static_cast<size_t>(count));
  for (int i = 0; i < count; ++i) a.emplace_back(values[i]);
  return JsonValue(std::move(a));
}

}  // namespace conelab::cli
