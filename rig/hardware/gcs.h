// PI's GCS 2.0 command language as a C-887-class hexapod controller speaks it over TCP: the one
// place its syntax lives (docs/hardware.md lists the choices made where PI's public
// documentation leaves a detail open; docs/hardware-sources.md the sources).
//
//   A command is a line: a mnemonic, a space, its arguments, LF ("MOV X 1.5 U 0.2\n"); a query
//   ends its mnemonic in "?" ("POS?\n"). Set commands never answer; an unknown or malformed one
//   is not answered either, it sets the controller's error, which ERR? returns and clears.
//   An answer is one or more lines; every line but the last ends in " \n" (space, LF).
//   Single-byte commands (#5 motion status, #7 ready, #24 stop all) are sent without LF.
//   Hexapod axes: X Y Z [mm] and U V W [deg] (rotations about the pivot point, SPI R S T [mm]).
//
// Pure functions over text; no I/O.
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "core/common/status.h"
#include "core/kinematics/stewart_geometry.h"
#include "core/math/pose.h"

namespace conelab::rig::gcs {

inline constexpr int kDefaultPort = 50000;
inline constexpr std::array<const char*, 6> kAxes = {"X", "Y", "Z", "U", "V", "W"};
inline constexpr std::array<const char*, 3> kPivotAxes = {"R", "S", "T"};

// Single-byte commands.
inline constexpr char kMotionStatus = 0x05;  // answers a hex bit mask of the moving axes
inline constexpr char kReady = 0x07;         // answers 0xB1 ready, 0xB0 busy
inline constexpr char kStopAll = 0x18;       // #24: stops everything, sets error 10
inline constexpr unsigned char kReadyByte = 0xB1;
inline constexpr unsigned char kBusyByte = 0xB0;

// Controller error codes conelab acts on (the controller has many more; ErrorMeaning names
// those it knows).
enum ErrorCode : int {
  kNoError = 0,
  kParameterSyntax = 1,
  kUnknownCommand = 2,
  kMoveWithoutReferenceOrServo = 5,
  kPositionOutOfLimits = 7,
  kVelocityOutOfLimits = 8,
  kPivotNotSettable = 9,
  kStopped = 10,
  kInvalidAxis = 15,
  kParameterOutOfRange = 17,
  kIllegalAxis = 23,
  kWrongParameterCount = 24,
  kInvalidNumber = 25,
  kMissingParameter = 26,
  kNotAllowedWhileMoving = 53,
  kWaveGeneratorActive = 73,
  kUnknownTable = 56,
  kRecordTableMissing = 57,
  kBadRecordOption = 58,
  kNotEnoughRecordedData = 77,
  kPositionUnknown = 214,
  kFollowingError = 504,
  kControllerBusy = 1005,
  kMotionError = 1024,
};

// What a code means, in PI's words paraphrased; "unknown error" for others.
std::string_view ErrorMeaning(int code);

// The status a controller error after `command` becomes: OUT_OF_RANGE for limits and ranges,
// FAILED_PRECONDITION for a state the command needs (servo, reference, not moving), ABORTED for
// a stop or a motion fault, INVALID_ARGUMENT for syntax, UNAVAILABLE for busy, INTERNAL else;
// the message names the command, the code and its meaning.
Status ControllerError(std::string_view command, int code);

// A number as GCS writes it: shortest round-trip decimal, never an exponent a controller might
// not read (1e-05 is written 0.00001).
std::string Number(double value);
// "X 1.5 Y 0 Z 20 U 0 V 0 W 0": the six axes with their values.
std::string AxisArguments(const std::array<double, 6>& values);

// Within `buffer`, the length of the first complete answer (its last line ends in LF without a
// space before it); nullopt while it is incomplete.
std::optional<size_t> CompleteAnswerLength(std::string_view buffer);
// The lines of one answer, each without its line end and trailing spaces.
std::vector<std::string> AnswerLines(std::string_view answer);
// An answer of "ITEM=VALUE" lines as item -> value text (items as written, values trimmed);
// DATA_LOSS naming the line that is not one.
StatusOr<std::map<std::string, std::string>> ItemValues(std::string_view answer);
// A whole number or a decimal number (finite); DATA_LOSS naming `what` otherwise.
StatusOr<double> ParseNumber(std::string_view text, std::string_view what);
StatusOr<int64_t> ParseInteger(std::string_view text, std::string_view what);

// A hexapod pose as GCS states it: X Y Z [mm], the platform's displacement from its home, and
// U V W [deg], its rotations about the pivot point (SPI R S T [mm], in the platform frame) —
// applied as R = Rz(W) Ry(V) Rx(U), the ZYX order of conelab's roll, pitch, yaw (a choice:
// docs/hardware.md).
using GcsPose = std::array<double, 6>;
Pose PoseOfGcs(const StewartGeometry& geometry, const GcsPose& gcs, const Eigen::Vector3d& pivot_mm);
GcsPose GcsOfPose(const StewartGeometry& geometry, const Pose& pose, const Eigen::Vector3d& pivot_mm);

// A GCS array (DRR? answers): "# KEY = VALUE" header lines up to "# END_HEADER", then rows of
// space-separated numbers.
struct GcsArray {
  std::map<std::string, std::string> header;
  std::vector<std::vector<double>> rows;
};
// DATA_LOSS naming the line for a malformed one, or rows of unequal width.
StatusOr<GcsArray> ParseGcsArray(std::string_view answer);
// The same written (the emulator's DRR? answer): header in the given order, rows with `decimals`.
std::string FormatGcsArray(const std::vector<std::pair<std::string, std::string>>& header,
                           const std::vector<std::vector<double>>& rows, int decimals);

// One line of a command as received: its mnemonic ("MOV", "POS?", "*IDN?") and its arguments
// split at spaces.
struct CommandLine {
  std::string mnemonic;
  std::vector<std::string> args;
};
CommandLine SplitCommand(std::string_view line);

}  // namespace conelab::rig::gcs
