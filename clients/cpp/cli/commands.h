// The `conelab` CLI's commands, grouped by topic; main() dispatches on "GROUP COMMAND".
#pragma once

#include <vector>

#include "clients/cpp/cli/args.h"
#include "conelab/v1/campaign.pb.h"
#include "core/kinematics/stewart_geometry.h"
#include "core/motion/motion.h"
#include "core/sensor/inclinometer_model.h"
#include "rig/point_runner.h"

namespace conelab::cli {

std::vector<CommandSpec> MotionCommands();
std::vector<CommandSpec> KinematicsCommands();
std::vector<CommandSpec> SimulateCommands();
std::vector<CommandSpec> SweepCommands();
std::vector<CommandSpec> ServerCommands();
std::vector<CommandSpec> IdentifyCommands();
std::vector<CommandSpec> ReportCommands();

// Campaign building shared by `sweep` and `campaign submit`: --preset NAME | --spec FILE with
// --replicates, --freqs, --device, --seed applied; the file's text and path are kept so errors
// can name the line.
v1::CampaignSpec CampaignFromArgs(const ParsedArgs& args, std::string* source_text,
                                  std::string* source_path);
void ApplyOverrides(const ParsedArgs& args, v1::CampaignSpec* spec);
std::vector<double> ParseFrequencyList(const std::string& text);

// Shared by the simulation commands.
OptionSpec DeviceOption();
OptionSpec SeedOption();
DeviceProfile ParseDevice(const ParsedArgs& args, const std::string& fallback);
uint64_t ParseSeed(const ParsedArgs& args);

// Options every command takes.
OptionSpec GeometryOption();
OptionSpec JsonOption();

// The motion options (--motion, --cone-angle, --freq, --deflection-deg, --freq-x, --freq-y,
// --axis, --amplitude). With `with_amplitude` false the cone angle / swing amplitude is not
// asked for (the envelope computes it).
std::vector<OptionSpec> MotionOptions(bool with_amplitude);
MotionSpec ParseMotion(const ParsedArgs& args, bool with_amplitude);

// The {"roll": {...}, "pitch": {...}} object of a point's axes.
JsonValue AxesJson(const rig::PointResult& result);

// --geometry FILE, or the built-in default geometry.
StewartGeometry LoadGeometry(const ParsedArgs& args);

}  // namespace conelab::cli
