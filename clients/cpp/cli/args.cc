#include "clients/cpp/cli/args.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>

namespace conelab::cli {
namespace {

const OptionSpec* FindOption(const CommandSpec& spec, std::string_view name) {
  for (const OptionSpec& option : spec.options) {
    if (option.name == name) return &option;
  }
  return nullptr;
}

}  // namespace

namespace {

// A bound as the user would type it: whole numbers in full (9007199254740991, not 9.00719925e+15).
std::string Bound(double v) {
  if (std::isinf(v)) return v < 0 ? "-inf" : "inf";
  if (v == std::floor(v) && std::fabs(v) < 1e16) return std::to_string(static_cast<long long>(v));
  return FormatNumber(v);
}

}  // namespace

std::string Range::ToString() const {
  std::string out = lo_open ? "(" : "[";
  out += Bound(lo);
  out += ", ";
  out += Bound(hi);
  out += hi_open ? ")" : "]";
  if (*unit) {
    out += ' ';
    out += unit;
  }
  return out;
}

bool Range::Contains(double value) const {
  if (!std::isfinite(value)) return false;
  if (lo_open ? !(value > lo) : !(value >= lo)) return false;
  if (hi_open ? !(value < hi) : !(value <= hi)) return false;
  return true;
}

std::optional<double> ParseFiniteDouble(std::string_view text) {
  if (text.empty()) return std::nullopt;
  // from_chars rejects a leading '+'; accept it as people type it.
  if (text.front() == '+') text.remove_prefix(1);
  double value = 0.0;
  const auto result = std::from_chars(text.data(), text.data() + text.size(), value);
  if (result.ec != std::errc() || result.ptr != text.data() + text.size()) return std::nullopt;
  if (!std::isfinite(value)) return std::nullopt;
  return value;
}

const std::string& ParsedArgs::Required(const std::string& name, std::string_view what) const {
  const auto it = values_.find(name);
  if (it == values_.end()) {
    throw UsageError("--" + name + " is required for '" + command_ + "' (" + std::string(what) +
                     ")");
  }
  return it->second;
}

std::optional<std::string> ParsedArgs::Optional(const std::string& name) const {
  const auto it = values_.find(name);
  if (it == values_.end()) return std::nullopt;
  return it->second;
}

double ParsedArgs::Number(const std::string& name, const Range& range,
                          std::string_view what) const {
  const std::string& text = Required(name, std::string(what) + ", " + range.ToString());
  const std::optional<double> value = ParseFiniteDouble(text);
  if (!value || !range.Contains(*value)) {
    throw UsageError("--" + name + " must be a number in " + range.ToString() + " (" +
                     std::string(what) + "), got '" + text + "'");
  }
  return *value;
}

int64_t ParsedArgs::WholeNumber(const std::string& name, const Range& range,
                                std::string_view what) const {
  const double value = Number(name, range, what);
  if (value != std::floor(value)) {
    throw UsageError("--" + name + " must be a whole number in " + range.ToString() + " (" +
                     std::string(what) + "), got '" + *Optional(name) + "'");
  }
  return static_cast<int64_t>(value);
}

double ParsedArgs::NumberOr(const std::string& name, const Range& range, double fallback) const {
  if (!Has(name)) return fallback;
  return Number(name, range, name);
}

std::vector<double> ParsedArgs::NumberList(const std::string& name, size_t count,
                                           const Range& range, std::string_view what) const {
  const std::string& text = Required(name, what);
  std::vector<double> values;
  size_t start = 0;
  while (true) {
    const size_t comma = text.find(',', start);
    const std::string_view item =
        std::string_view(text).substr(start, comma == std::string::npos ? std::string::npos
                                                                        : comma - start);
    const std::optional<double> value = ParseFiniteDouble(item);
    if (!value) {
      throw UsageError("--" + name + " expects " + std::to_string(count) +
                       " comma-separated numbers (" + std::string(what) + "), got '" + text +
                       "'");
    }
    values.push_back(*value);
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  if (values.size() != count) {
    throw UsageError("--" + name + " expects " + std::to_string(count) +
                     " comma-separated numbers (" + std::string(what) + "), got " +
                     std::to_string(values.size()));
  }
  for (size_t i = 0; i < values.size(); ++i) {
    if (!range.Contains(values[i])) {
      throw UsageError("--" + name + ": value " + std::to_string(i + 1) + " must be in " +
                       range.ToString() + ", got " + FormatNumber(values[i]));
    }
  }
  return values;
}

std::string ParsedArgs::Choice(const std::string& name, const std::vector<std::string>& choices,
                               std::string_view what) const {
  std::string list;
  for (const std::string& c : choices) list += (list.empty() ? "" : "|") + c;
  const std::string& value = Required(name, std::string(what) + ": " + list);
  for (const std::string& c : choices) {
    if (c == value) return value;
  }
  throw UsageError("--" + name + " must be one of " + list + ", got '" + value + "'");
}

void ParsedArgs::Forbid(const std::string& name, std::string_view reason) const {
  if (Has(name)) throw UsageError("--" + name + " " + std::string(reason));
}

ParsedArgs ParseOptions(const CommandSpec& spec, int argc, char** argv, int first) {
  std::map<std::string, std::string> values;
  for (int i = first; i < argc; ++i) {
    std::string_view arg = argv[i];
    if (!spec.positional.empty() && !values.count("_") &&
        (arg.size() < 2 || arg.substr(0, 2) != "--")) {
      values["_"] = std::string(arg);
      continue;
    }
    if (arg.size() < 3 || arg.substr(0, 2) != "--") {
      throw UsageError("unexpected argument '" + std::string(arg) + "' for '" + spec.path +
                       "' (options start with --; see conelab " + spec.path + " --help)");
    }
    arg.remove_prefix(2);
    std::optional<std::string> inline_value;
    if (const size_t eq = arg.find('='); eq != std::string_view::npos) {
      inline_value = std::string(arg.substr(eq + 1));
      arg = arg.substr(0, eq);
    }
    const OptionSpec* option = FindOption(spec, arg);
    if (option == nullptr) {
      throw UsageError("unknown option --" + std::string(arg) + " for '" + spec.path +
                       "' (see conelab " + spec.path + " --help)");
    }
    if (values.count(option->name)) {
      throw UsageError("--" + option->name + " is given more than once");
    }
    if (option->metavar.empty()) {
      if (inline_value) throw UsageError("--" + option->name + " takes no value");
      values[option->name] = "";
      continue;
    }
    if (inline_value) {
      values[option->name] = *inline_value;
    } else if (i + 1 < argc) {
      values[option->name] = argv[++i];
    } else {
      throw UsageError("--" + option->name + " needs a value " + option->metavar + " (" +
                       option->help + ")");
    }
  }
  if (!spec.positional.empty() && !values.count("_")) {
    throw UsageError("'" + spec.path + "' needs " + spec.positional + " (conelab " + spec.path +
                     " " + spec.positional + ")");
  }
  return ParsedArgs(spec.path, std::move(values));
}

namespace {
int g_exit_code = 0;
}  // namespace

void SetExitCode(int code) { g_exit_code = code; }
int ExitCode() { return g_exit_code; }

std::string CommandHelp(const CommandSpec& spec) {
  std::string out = "conelab " + spec.path + (spec.positional.empty() ? "" : " " + spec.positional) +
                    " — " + spec.summary + "\n\nOptions:\n";
  size_t width = 0;
  for (const OptionSpec& o : spec.options) {
    width = std::max(width, o.name.size() + (o.metavar.empty() ? 0 : o.metavar.size() + 1));
  }
  for (const OptionSpec& o : spec.options) {
    std::string left = "--" + o.name + (o.metavar.empty() ? "" : " " + o.metavar);
    out += "  " + left + std::string(width + 4 - left.size(), ' ') + o.help + "\n";
  }
  return out;
}

}  // namespace conelab::cli
