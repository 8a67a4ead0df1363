// Command-line options of the `conelab` CLI: each command declares its options (name, value
// placeholder, unit and help) once; the same table drives parsing, validation messages and
// --help. Bad input raises UsageError, which main() turns into one line on stderr and exit 2.
#pragma once

#include <functional>
#include <cstdint>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "clients/cpp/cli/json_output.h"
#include "core/common/format.h"

namespace conelab::cli {

// Bad input: the message names the option and the allowed range. Exit status 2.
class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A call the server refused for another reason than its input (permission, authentication, an
// unavailable server or database, a deadline): its status code and message. Exit status 1.
class ServerRefusal : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct OptionSpec {
  std::string name;     // without the leading "--"
  std::string metavar;  // "DEG", "X,Y,Z"; empty for a flag
  std::string help;     // what it is, with its unit and range
};

// A closed numeric interval with optionally open ends, and its unit, for validation messages.
struct Range {
  double lo;
  double hi;
  bool lo_open = false;
  bool hi_open = false;
  const char* unit = "";
  std::string ToString() const;  // "(0, 100] Hz"
  bool Contains(double value) const;
};

class ParsedArgs {
 public:
  ParsedArgs(std::string command, std::map<std::string, std::string> values)
      : command_(std::move(command)), values_(std::move(values)) {}

  const std::string& command() const { return command_; }
  bool Has(const std::string& name) const { return values_.count(name) != 0; }
  bool Flag(const std::string& name) const { return Has(name); }

  // The raw value; UsageError "--name is required (help)" when absent.
  const std::string& Required(const std::string& name, std::string_view what) const;
  std::optional<std::string> Optional(const std::string& name) const;

  // A finite number within `range`.
  double Number(const std::string& name, const Range& range, std::string_view what) const;
  double NumberOr(const std::string& name, const Range& range, double fallback) const;
  // A whole number within `range`; "--name must be a whole number" for a fraction.
  int64_t WholeNumber(const std::string& name, const Range& range, std::string_view what) const;
  // Exactly `count` comma-separated finite numbers, each within `range`.
  std::vector<double> NumberList(const std::string& name, size_t count, const Range& range,
                                 std::string_view what) const;
  // One of `choices`.
  std::string Choice(const std::string& name, const std::vector<std::string>& choices,
                     std::string_view what) const;

  // UsageError unless option `name` is absent: it does not apply in this context.
  void Forbid(const std::string& name, std::string_view reason) const;

 private:
  std::string command_;
  std::map<std::string, std::string> values_;
};

// Parses a finite double from the whole of `text`; nullopt for anything else (incl. nan, inf).
std::optional<double> ParseFiniteDouble(std::string_view text);

struct CommandSpec {
  std::string path;     // "kinematics ik"
  std::string summary;  // one line
  std::vector<OptionSpec> options;
  std::function<JsonValue(const ParsedArgs&)> run;
  // The name of the one positional argument ("ID"), or empty for none. Its value is the
  // option "_" of ParsedArgs.
  std::string positional = "";
  // The human-readable form of the result; default ToText.
  std::function<std::string(const JsonValue&)> text = nullptr;
};

// Parses argv[first..] against `spec`'s options (--name VALUE, --name=VALUE, --flag).
ParsedArgs ParseOptions(const CommandSpec& spec, int argc, char** argv, int first);

std::string CommandHelp(const CommandSpec& spec);

// A command's exit status when it succeeds but has a verdict to give (e.g. `campaign wait` on a
// failed campaign); 0 unless set.
void SetExitCode(int code);
int ExitCode();

}  // namespace conelab::cli
