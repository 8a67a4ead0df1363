#include "rig/hardware/gcs.h"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include <Eigen/Geometry>

#include "core/common/format.h"
#include "core/math/rotation.h"
#include "core/math/units.h"

namespace conelab::rig::gcs {
namespace {

std::string_view Trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t' || s.front() == '\r')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r' || s.back() == '\n')) s.remove_suffix(1);
  return s;
}

}  // namespace

std::string_view ErrorMeaning(int code) {
  switch (code) {
    case kNoError: return "no error";
    case kParameterSyntax: return "parameter syntax error";
    case kUnknownCommand: return "unknown command";
    case 3: return "command too long";
    case kMoveWithoutReferenceOrServo: return "move on an unreferenced axis or with servo off";
    case kPositionOutOfLimits: return "position out of limits";
    case kVelocityOutOfLimits: return "velocity out of limits";
    case kPivotNotSettable: return "pivot point set while U, V and W are not all 0";
    case kStopped: return "controller stopped by command";
    case kInvalidAxis: return "invalid axis identifier";
    case kParameterOutOfRange: return "parameter out of range";
    case kIllegalAxis: return "illegal axis";
    case kWrongParameterCount: return "incorrect number of parameters";
    case kInvalidNumber: return "invalid floating point number";
    case kMissingParameter: return "parameter missing";
    case kNotAllowedWhileMoving: return "not allowed while the platform moves";
    case kUnknownTable: return "unknown table";
    case kRecordTableMissing: return "record table does not exist";
    case kBadRecordOption: return "bad record option";
    case kNotEnoughRecordedData: return "not enough recorded data";
    case kWaveGeneratorActive: return "motion commands not allowed while the wave generator runs";
    case 91: return "move not possible: it would cause a collision";
    case kPositionUnknown: return "position calculations failed";
    case kFollowingError: return "following error of a strut";
    case 508: return "move not permitted by the limit settings";
    case kControllerBusy: return "controller busy with a long operation";
    case kMotionError: return "motion error: position error too large, servo switched off";
    default: return "unknown error";
  }
}

Status ControllerError(std::string_view command, int code) {
  StatusCode status = StatusCode::kInternal;
  switch (code) {
    case kPositionOutOfLimits:
    case kVelocityOutOfLimits:
    case kParameterOutOfRange:
    case 91:
    case 508:
      status = StatusCode::kOutOfRange;
      break;
    case kMoveWithoutReferenceOrServo:
    case kPivotNotSettable:
    case kNotAllowedWhileMoving:
    case kWaveGeneratorActive:
      status = StatusCode::kFailedPrecondition;
      break;
    case kNotEnoughRecordedData:
      status = StatusCode::kOutOfRange;
      break;
    case kStopped:
    case kPositionUnknown:
    case kFollowingError:
    case kMotionError:
      status = StatusCode::kAborted;
      break;
    case kParameterSyntax:
    case kUnknownCommand:
    case kInvalidAxis:
    case kIllegalAxis:
    case kWrongParameterCount:
    case kInvalidNumber:
    case kMissingParameter:
    case kUnknownTable:
    case kRecordTableMissing:
    case kBadRecordOption:
      status = StatusCode::kInvalidArgument;
      break;
    case kControllerBusy:
      status = StatusCode::kUnavailable;
      break;
    default:
      break;
  }
  std::string shown(command.substr(0, 60));
  while (!shown.empty() && (shown.back() == '\n' || shown.back() == ' ')) shown.pop_back();
  return Status(status, "hexapod controller: GCS error " + std::to_string(code) + " (" +
                            std::string(ErrorMeaning(code)) + ") after '" + shown + "'");
}

std::string Number(double value) {
  if (value == 0.0) return "0";
  char buffer[400];  // the longest fixed form of a finite double fits
  const auto shortest = std::to_chars(buffer, buffer + sizeof buffer, value, std::chars_format::fixed);
  return std::string(buffer, shortest.ptr);
}

std::string AxisArguments(const std::array<double, 6>& values) {
  std::string out;
  for (size_t i = 0; i < values.size(); ++i) {
    out += (i ? " " : "") + std::string(kAxes[i]) + " " + Number(values[i]);
  }
  return out;
}

std::optional<size_t> CompleteAnswerLength(std::string_view buffer) {
  size_t start = 0;
  while (true) {
    const size_t lf = buffer.find('\n', start);
    if (lf == std::string_view::npos) return std::nullopt;
    if (lf == 0 || buffer[lf - 1] != ' ') return lf + 1;  // a last line
    start = lf + 1;
  }
}

std::vector<std::string> AnswerLines(std::string_view answer) {
  std::vector<std::string> lines;
  size_t start = 0;
  while (start < answer.size()) {
    size_t lf = answer.find('\n', start);
    if (lf == std::string_view::npos) lf = answer.size();
    lines.emplace_back(Trim(answer.substr(start, lf - start)));
    start = lf + 1;
  }
  return lines;
}

StatusOr<std::map<std::string, std::string>> ItemValues(std::string_view answer) {
  std::map<std::string, std::string> out;
  for (const std::string& line : AnswerLines(answer)) {
    const size_t eq = line.find('=');
    if (eq == std::string::npos || eq == 0) {
      return Status(StatusCode::kDataLoss, "hexapod controller: answer line " + QuoteForMessage(line) +
                                               " is not ITEM=VALUE");
    }
    out[std::string(Trim(std::string_view(line).substr(0, eq)))] = std::string(Trim(std::string_view(line).substr(eq + 1)));
  }
  return out;
}

StatusOr<double> ParseNumber(std::string_view text, std::string_view what) {
  const std::string t(Trim(text));
  char* end = nullptr;
  const double v = t.empty() ? 0.0 : std::strtod(t.c_str(), &end);
  if (t.empty() || end != t.c_str() + t.size() || !std::isfinite(v)) {
    return Status(StatusCode::kDataLoss, "hexapod controller: " + std::string(what) + " " + QuoteForMessage(t) +
                                             " is not a number");
  }
  return v;
}

StatusOr<int64_t> ParseInteger(std::string_view text, std::string_view what) {
  const std::string_view t = Trim(text);
  int64_t v = 0;
  const auto parsed = std::from_chars(t.data(), t.data() + t.size(), v);
  if (t.empty() || parsed.ec != std::errc() || parsed.ptr != t.data() + t.size()) {
    return Status(StatusCode::kDataLoss, "hexapod controller: " + std::string(what) + " " +
                                             QuoteForMessage(std::string(t)) + " is not a whole number");
  }
  return v;
}

StatusOr<GcsArray> ParseGcsArray(std::string_view answer) {
  GcsArray out;
  bool in_header = true;
  size_t width = 0;
  for (const std::string& line : AnswerLines(answer)) {
    if (in_header) {
      if (line.empty() || line[0] != '#') {
        return Status(StatusCode::kDataLoss, "hexapod controller: data recorder header line " + QuoteForMessage(line) +
                                                 " does not start with '#'");
      }
      const std::string_view body = Trim(std::string_view(line).substr(1));
      if (body == "END_HEADER") {
        in_header = false;
        continue;
      }
      const size_t eq = body.find('=');
      if (eq != std::string_view::npos) out.header[std::string(Trim(body.substr(0, eq)))] = std::string(Trim(body.substr(eq + 1)));
      continue;
    }
    std::vector<double> row;
    size_t start = 0;
    while (start < line.size()) {
      size_t end = line.find(' ', start);
      if (end == std::string::npos) end = line.size();
      if (end > start) {
        StatusOr<double> v = ParseNumber(std::string_view(line).substr(start, end - start), "data recorder value");
        if (!v.ok()) return v.status();
        row.push_back(*v);
      }
      start = end + 1;
    }
    if (out.rows.empty()) width = row.size();
    if (row.size() != width || width == 0) {
      return Status(StatusCode::kDataLoss, "hexapod controller: data recorder row " + std::to_string(out.rows.size() + 1) +
                                               " has " + std::to_string(row.size()) + " values, the first had " +
                                               std::to_string(width));
    }
    out.rows.push_back(std::move(row));
  }
  if (in_header) return Status(StatusCode::kDataLoss, "hexapod controller: data recorder answer without # END_HEADER");
  return out;
}

std::string FormatGcsArray(const std::vector<std::pair<std::string, std::string>>& header,
                           const std::vector<std::vector<double>>& rows, int decimals) {
  std::string out;
  for (const auto& [key, value] : header) out += "# " + key + " = " + value + " \n";
  out += rows.empty() ? "# END_HEADER\n" : "# END_HEADER \n";
  for (size_t r = 0; r < rows.size(); ++r) {
    for (size_t c = 0; c < rows[r].size(); ++c) out += (c ? " " : "") + FormatFixed(rows[r][c], decimals);
    out += r + 1 < rows.size() ? " \n" : "\n";
  }
  return out;
}

Pose PoseOfGcs(const StewartGeometry& geometry, const GcsPose& gcs, const Eigen::Vector3d& pivot_mm) {
  const Eigen::Quaterniond q = QuaternionFromEulerZyx({DegToRad(gcs[3]), DegToRad(gcs[4]), DegToRad(gcs[5])});
  const Eigen::Vector3d r_P = pivot_mm * 1e-3;
  Pose pose;
  pose.q_BP = q;
  // The pivot stays where it was (at home it is r_P from the platform origin): p + R r = home + r + t.
  pose.p_BP_B = geometry.HomePose().p_BP_B + Eigen::Vector3d(gcs[0], gcs[1], gcs[2]) * 1e-3 + r_P - (q * r_P);
  return pose;
}

GcsPose GcsOfPose(const StewartGeometry& geometry, const Pose& pose, const Eigen::Vector3d& pivot_mm) {
  const Eigen::Vector3d r_P = pivot_mm * 1e-3;
  const Eigen::Vector3d t = pose.p_BP_B - geometry.HomePose().p_BP_B - r_P + (pose.q_BP * r_P);
  const EulerZyx e = EulerZyxFromQuaternion(pose.q_BP);
  return {t.x() * 1e3, t.y() * 1e3, t.z() * 1e3, RadToDeg(e.roll_rad), RadToDeg(e.pitch_rad), RadToDeg(e.yaw_rad)};
}

CommandLine SplitCommand(std::string_view line) {
  CommandLine out;
  line = Trim(line);
  size_t start = 0;
  bool first = true;
  while (start < line.size()) {
    while (start < line.size() && line[start] == ' ') ++start;
    size_t end = line.find(' ', start);
    if (end == std::string_view::npos) end = line.size();
    if (end > start) {
      std::string word(line.substr(start, end - start));
      if (first) {
        out.mnemonic = std::move(word);
        first = false;
      } else {
        out.args.push_back(std::move(word));
      }
    }
    start = end + 1;
  }
  return out;
}

}  // namespace conelab::rig::gcs
