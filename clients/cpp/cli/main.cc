// conelab — the command-line client. Local commands (motion, kinematics) run the core math
// directly; server commands talk to a rig server over gRPC (added with the server).
//
// Exit status: 0 success, 2 bad input (one line on stderr naming the option and its range),
// 1 an unexpected internal failure. stdout holds either the complete result or nothing.
#include <cstdio>
#include <exception>
#include <string>
#include <vector>

#include "clients/cpp/cli/commands.h"

namespace conelab::cli {
namespace {

std::vector<CommandSpec> AllCommands() {
  std::vector<CommandSpec> all;
  for (auto group : {MotionCommands(), KinematicsCommands(), SimulateCommands(), SweepCommands(), ServerCommands()}) {
    for (auto& command : group) all.push_back(std::move(command));
  }
  return all;
}

std::string TopHelp(const std::vector<CommandSpec>& commands) {
  std::string out =
      "conelab — dynamic tilt testing of MEMS inclinometers with conical motions on a 6-DOF "
      "Stewart platform\n\n"
      "Usage: conelab GROUP COMMAND [OPTIONS]   (conelab GROUP COMMAND --help for one command)\n"
      "Angles in degrees, lengths in metres, time in seconds, frequencies in hertz.\n"
      "Exit status: 0 success, 2 bad input, 1 internal error.\n";
  for (const CommandSpec& c : commands) out += "\n" + CommandHelp(c);
  return out;
}

int Run(int argc, char** argv) {
  const std::vector<CommandSpec> commands = AllCommands();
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
  if (result.IsNull()) return ExitCode();  // a streaming command printed as it went
  std::string text, error;
  if (args.Flag("json")) {
    if (!result.ToJson(&text, &error)) {
      std::fprintf(stderr, "conelab: internal error: %s\n", error.c_str());
      return 1;
    }
    text += '\n';
  } else {
    // Check finiteness the same way before printing text.
    std::string json;
    if (!result.ToJson(&json, &error)) {
      std::fprintf(stderr, "conelab: internal error: %s\n", error.c_str());
      return 1;
    }
    text = command->text ? command->text(result) : result.ToText();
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
