#include "clients/cpp/cli/json_value.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>

namespace conelab::cli {
namespace {

void AppendShortest(double value, std::string* out) {
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, value);
  out->append(buffer, result.ptr);
}

void AppendQuoted(std::string_view s, std::string* out) {
  out->push_back('"');
  for (const char c : s) {
    switch (c) {
      case '"': out->append("\\\""); break;
      case '\\': out->append("\\\\"); break;
      case '\n': out->append("\\n"); break;
      case '\r': out->append("\\r"); break;
      case '\t': out->append("\\t"); break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          char escape[8];
          std::snprintf(escape, sizeof escape, "\\u%04x", static_cast<unsigned>(c));
          out->append(escape);
        } else {
          out->push_back(c);
        }
    }
  }
  out->push_back('"');
}

std::string TextNumber(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.10g", value);
  return buffer;
}

}  // namespace

const JsonValue* JsonValue::Get(std::string_view key) const {
  const Object* o = object();
  if (o == nullptr) return nullptr;
  for (const auto& [k, v] : *o) {
    if (k == key) return &v;
  }
  return nullptr;
}

double JsonValue::Number() const {
  if (const double* d = std::get_if<double>(&rep_)) return *d;
  if (const int64_t* i = std::get_if<int64_t>(&rep_)) return static_cast<double>(*i);
  return std::nan("");
}

JsonValue& JsonValue::Set(std::string key, JsonValue value) {
  if (!std::holds_alternative<Object>(rep_)) rep_ = Object{};
  std::get<Object>(rep_).emplace_back(std::move(key), std::move(value));
  return *this;
}

bool JsonValue::ToJson(std::string* out, std::string* error) const {
  out->clear();
  return Write(out, error, "");
}

bool JsonValue::Write(std::string* out, std::string* error, const std::string& path) const {
  if (std::holds_alternative<std::monostate>(rep_)) {
    out->append("null");
  } else if (const bool* b = std::get_if<bool>(&rep_)) {
    out->append(*b ? "true" : "false");
  } else if (const double* d = std::get_if<double>(&rep_)) {
    if (!std::isfinite(*d)) {
      *error = "non-finite value at '" + path + "'";
      return false;
    }
    AppendShortest(*d, out);
  } else if (const int64_t* i = std::get_if<int64_t>(&rep_)) {
    out->append(std::to_string(*i));
  } else if (const std::string* s = std::get_if<std::string>(&rep_)) {
    AppendQuoted(*s, out);
  } else if (const Array* a = std::get_if<Array>(&rep_)) {
    out->push_back('[');
    for (size_t k = 0; k < a->size(); ++k) {
      if (k) out->append(", ");
      if (!(*a)[k].Write(out, error, path + "[" + std::to_string(k) + "]")) return false;
    }
    out->push_back(']');
  } else if (const Object* o = std::get_if<Object>(&rep_)) {
    out->push_back('{');
    for (size_t k = 0; k < o->size(); ++k) {
      if (k) out->append(", ");
      AppendQuoted((*o)[k].first, out);
      out->append(": ");
      const std::string child = path.empty() ? (*o)[k].first : path + "." + (*o)[k].first;
      if (!(*o)[k].second.Write(out, error, child)) return false;
    }
    out->push_back('}');
  }
  return true;
}

std::string JsonValue::ToText() const {
  std::string out;
  WriteText(&out, 0);
  return out;
}

void JsonValue::WriteText(std::string* out, int indent) const {
  const Object* o = std::get_if<Object>(&rep_);
  if (o != nullptr && indent < 0) {
    // An object inside an array: compact JSON on the line.
    std::string json, error;
    if (Write(&json, &error, "")) out->append(json);
    return;
  }
  if (o != nullptr) {
    size_t width = 0;
    for (const auto& [key, value] : *o) width = std::max(width, key.size());
    for (const auto& [key, value] : *o) {
      out->append(static_cast<size_t>(indent), ' ');
      out->append(key);
      if (value.object() != nullptr) {
        out->append(":\n");
        value.WriteText(out, indent + 2);
        continue;
      }
      out->append(": ");
      out->append(width - key.size(), ' ');
      value.WriteText(out, -1);
      out->push_back('\n');
    }
    return;
  }
  if (const double* d = std::get_if<double>(&rep_)) {
    out->append(TextNumber(*d));
  } else if (const std::string* s = std::get_if<std::string>(&rep_)) {
    out->append(*s);
  } else if (const Array* a = std::get_if<Array>(&rep_)) {
    out->push_back('[');
    for (size_t k = 0; k < a->size(); ++k) {
      if (k) out->append(", ");
      (*a)[k].WriteText(out, -1);
    }
    out->push_back(']');
  } else {
    std::string json, error;
    if (Write(&json, &error, "")) out->append(json);
  }
}

JsonValue NumberArray(const double* values, int count) {
  JsonValue::Array a;
  a.reserve(static_cast<size_t>(count));
  for (int i = 0; i < count; ++i) a.emplace_back(values[i]);
  return JsonValue(std::move(a));
}

}  // namespace conelab::cli
