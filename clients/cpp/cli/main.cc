// conelab — the command-line client. Local commands (motion, kinematics) run the core math
// directly; server commands talk to a rig server over gRPC (added with the server).
//
// Exit status: 0 success, 2 bad input (one line on stderr naming the option and its range),
// 1 an unexpected internal failure. stdout holds either the complete result or nothing.
#include <algorithm>
#include <cstdio>
#include <exception>
#include <string>
#include <vector>

#include "clients/cpp/cli/commands.h"

#ifndef CONELAB_VERSION
#define CONELAB_VERSION "0.0.0"
#endif

namespace conelab::cli {
namespace {

std::vector<CommandSpec> AllCommands() {
  std::vector<CommandSpec> all;
  for (auto group : {MotionCommands(), KinematicsCommands(), SimulateCommands(), SweepCommands(), IdentifyCommands(), ServerCommands(), ReportCommands()}) {
    for (auto& command : group) all.push_back(std::move(command));
  }
  return all;
}

std::string TopHelp(const std::vector<CommandSpec>& commands) {
  std::string out =
      "conelab — dynamic tilt testing of MEMS inclinometers with conical motions\n"
      "on a 6-DOF Stewart platform\n\n"
      "Usage: conelab [--server ADDR] [--json] [--token-file F] [--ca F] GROUP COMMAND [OPTIONS]\n"
      "       (conelab GROUP COMMAND --help for one command; the options before GROUP may also\n"
      "       come between GROUP and COMMAND or after it; --cert F --key F: a client certificate)\n"
      "Angles in degrees, lengths in metres, time in seconds, frequencies in hertz.\n"
      "Exit status: 0 success, 2 bad input, 1 a server's refusal or an internal error.\n\n"
      "Commands (conelab COMMAND --help: its options, each with its unit and range):\n";
  // One line a command, in one screen: its summary up to the first clause.
  size_t width = 0;
  for (const CommandSpec& c : commands) width = std::max(width, c.path.size());
  for (const CommandSpec& c : commands) {
    std::string summary = c.summary;
    for (const char* cut : {"; ", " (", ": "}) {
      const size_t at = summary.find(cut);
      if (at != std::string::npos && at >= 20) summary = summary.substr(0, at);
    }
    if (summary.size() > 78 - width) {
      size_t at = summary.rfind(' ', 78 - width - 2);
      summary = summary.substr(0, at == std::string::npos ? 78 - width - 2 : at) + " …";
    }
    out += "  " + c.path + std::string(width - c.path.size() + 2, ' ') + summary + "\n";
  }
  out += "\nconelab --version: its version.\n";
  return out;
}

// Options a user may give anywhere, as with git or kubectl: before the group, between the group
// and the command, or after it (`conelab --server HOST:PORT campaign list`, `conelab campaign
// --json list`); the value-taking ones need their value. They are moved behind the command,
// whose own parser then checks them like any other option.
const std::vector<std::pair<std::string, bool>> kGlobalOptions = {
    {"--json", false}, {"--server", true}, {"--token-file", true},
    {"--ca", true},    {"--cert", true},   {"--key", true}};

// argv with the global options among the command's words moved after them. Scanning stops at the
// second word or at the command's first own option: from there on, the command's parser reads.
std::vector<char*> CommandFirst(int argc, char** argv) {
  std::vector<char*> globals, rest{argv[0]};
  int i = 1, words = 0;
  for (; i < argc && words < 2; ++i) {
    const std::string arg = argv[i];
    const std::string name = arg.substr(0, arg.find('='));
    const auto known = std::find_if(kGlobalOptions.begin(), kGlobalOptions.end(),
                                    [&](const auto& o) { return o.first == name; });
    if (known != kGlobalOptions.end()) {
      globals.push_back(argv[i]);
      if (known->second && arg.find('=') == std::string::npos) {
        if (i + 1 >= argc) throw UsageError(name + " needs a value (see conelab --help)");
        globals.push_back(argv[++i]);
      }
      continue;
    }
    if (arg.rfind("--", 0) == 0 && words == 0 && arg != "--help" && arg != "--version") {
      throw UsageError("unknown option " + name + " before the command (options there: --server, "
                       "--json, --token-file, --ca, --cert, --key; see conelab --help)");
    }
    if (arg.rfind("-", 0) == 0) break;  // the command's own options
    rest.push_back(argv[i]);
    ++words;
  }
  for (; i < argc; ++i) rest.push_back(argv[i]);
  rest.insert(rest.end(), globals.begin(), globals.end());
  return rest;
}

int Run(int argc_in, char** argv_in) {
  const std::vector<CommandSpec> commands = AllCommands();
  std::vector<char*> reordered = CommandFirst(argc_in, argv_in);
  const int argc = static_cast<int>(reordered.size());
  char** argv = reordered.data();
  if (argc >= 2 && std::string(argv[1]) == "--version") {
    std::printf("conelab %s\n", CONELAB_VERSION);
    return 0;
  }
  if (argc < 2 || std::string(argv[1]) == "--help" || std::string(argv[1]) == "-h" ||
      std::string(argv[1]) == "help") {
    std::fputs(TopHelp(commands).c_str(), stdout);
    return argc < 2 ? 2 : 0;
  }
  // A command is one word ("simulate") or two ("kinematics ik"); the longest match wins.
  const std::string group = argv[1];
  const CommandSpec* command = nullptr;
  int first_option = 2;
  for (const CommandSpec& c : commands) {
    if (c.path == group) command = &c;
  }
  if (command == nullptr && argc >= 3) {
    const std::string name = group + " " + argv[2];
    for (const CommandSpec& c : commands) {
      if (c.path == name) {
        command = &c;
        first_option = 3;
      }
    }
  }
  if (command == nullptr) {
    std::string list;
    for (const CommandSpec& c : commands) {
      if (c.path.rfind(group + " ", 0) == 0) list += (list.empty() ? "" : ", ") + c.path;
    }
    if (list.empty()) throw UsageError("unknown command '" + group + "' (see conelab --help)");
    if (argc >= 3 && (std::string(argv[2]) == "--help" || std::string(argv[2]) == "-h")) {
      for (const CommandSpec& c : commands) {
        if (c.path.rfind(group + " ", 0) == 0) std::fputs((CommandHelp(c) + "\n").c_str(), stdout);
      }
      return 0;
    }
    const std::string name = argc >= 3 ? group + " " + argv[2] : group;
    throw UsageError("unknown command '" + name + "' (commands: " + list + ")");
  }
  for (int i = first_option; i < argc; ++i) {
    if (std::string(argv[i]) == "--help" || std::string(argv[i]) == "-h") {
      std::fputs(CommandHelp(*command).c_str(), stdout);
      return 0;
    }
  }
  const ParsedArgs args = ParseOptions(*command, argc, argv, first_option);
  const JsonValue result = command->run(args);
  if (result.is_null()) return ExitCode();  // a streaming command printed as it went
  std::string text, error;
  if (args.Flag("json")) {
    if (!ToJson(result, &text, &error)) {
      std::fprintf(stderr, "conelab: internal error: %s\n", error.c_str());
      return 1;
    }
    text += '\n';
  } else {
    // Check finiteness the same way before printing text.
    std::string json;
    if (!ToJson(result, &json, &error)) {
      std::fprintf(stderr, "conelab: internal error: %s\n", error.c_str());
      return 1;
    }
    text = command->text ? command->text(result) : ToText(result);
  }
  std::fputs(text.c_str(), stdout);
  return std::fflush(stdout) == 0 ? ExitCode() : 1;
}

}  // namespace
}  // namespace conelab::cli

int main(int argc, char** argv) {
  try {
    return conelab::cli::Run(argc, argv);
  } catch (const conelab::cli::UsageError& e) {
    std::fprintf(stderr, "conelab: %s\n", e.what());
    return 2;
  } catch (const conelab::cli::ServerRefusal& e) {
    std::fprintf(stderr, "conelab: %s\n", e.what());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "conelab: internal error: %s\n", e.what());
    return 1;
  }
}
