#include <cmath>

#include "clients/cpp/cli/commands.h"
#include "clients/cpp/cli/text_table.h"
#include "core/common/format.h"
#include "rig/point_runner.h"
#include "core/kinematics/envelope.h"
#include "core/kinematics/stewart_kinematics.h"
#include "core/math/rotation.h"
#include "core/math/units.h"

namespace conelab::cli {
namespace {

JsonValue Points(const std::array<Eigen::Vector3d, kLegCount>& points) {
  JsonArray out;
  for (const Eigen::Vector3d& p : points) out.push_back(NumberArray(p.data(), 3));
  return JsonValue(std::move(out));
}

JsonValue LegsJson(const LegVector& legs) { return NumberArray(legs.data(), kLegCount); }

JsonValue Geometry(const ParsedArgs& args) {
  const StewartGeometry g = LoadGeometry(args);
  JsonValue out;
  out["base_joints_m"] = Points(g.p_BA_B);
  out["platform_joints_m"] = Points(g.p_PB_P);
  out["home_height_m"] = g.home_height_m;
  out["leg_min_m"] = g.leg_min_m;
  out["leg_max_m"] = g.leg_max_m;
  out["leg_speed_max_m_s"] = g.leg_speed_max_m_s;
  out["leg_acceleration_max_m_s2"] = g.leg_acceleration_max_m_s2;
  out["home_legs_m"] = LegsJson(InverseKinematics(g, g.HomePose()));
  return out;
}

JsonValue Ik(const ParsedArgs& args) {
  const StewartGeometry g = LoadGeometry(args);
  const std::vector<double> v = args.NumberList(
      "pose", 6, Range{-1e3, 1e3, false, false, ""}, "X,Y,Z in m and ROLL,PITCH,YAW in deg");
  if (!(std::fabs(v[4]) < 90.0)) {
    throw UsageError("--pose: PITCH must be in (-90, 90) deg, got " + FormatNumber(v[4]));
  }
  for (const int k : {3, 5}) {
    if (!(std::fabs(v[static_cast<size_t>(k)]) <= 180.0)) {
      throw UsageError(std::string("--pose: ") + (k == 3 ? "ROLL" : "YAW") +
                       " must be in [-180, 180] deg, got " + FormatNumber(v[static_cast<size_t>(k)]));
    }
  }
  Pose pose;
  pose.p_BP_B = {v[0], v[1], v[2]};
  pose.q_BP = QuaternionFromEulerZyx({DegToRad(v[3]), DegToRad(v[4]), DegToRad(v[5])});
  const Status reachable = CheckWorkspace(g, pose);
  if (!reachable.ok()) throw UsageError("--pose is outside the workspace: " + reachable.message());
  JsonValue out;
  out["legs_m"] = LegsJson(InverseKinematics(g, pose));
  return out;
}

JsonValue Fk(const ParsedArgs& args) {
  const StewartGeometry g = LoadGeometry(args);
  const std::vector<double> v =
      args.NumberList("legs", kLegCount, Range{0.0, 1e3, true, false, "m"}, "L1,...,L6 in m");
  LegVector legs;
  for (int i = 0; i < kLegCount; ++i) {
    legs[i] = v[static_cast<size_t>(i)];
    if (legs[i] < g.leg_min_m || legs[i] > g.leg_max_m) {
      throw UsageError("--legs: L" + std::to_string(i + 1) + " = " + FormatNumber(legs[i]) +
                       " m is outside the stroke [" + FormatNumber(g.leg_min_m) + ", " +
                       FormatNumber(g.leg_max_m) + "] m");
    }
  }
  const FkResult fk = ForwardKinematics(g, legs, g.HomePose());
  if (!fk.ok()) throw UsageError("--legs: " + FkFailureStatus(fk).message());
  if (!(fk.pose.p_BP_B.z() > 0.0)) {
    throw UsageError("--legs: no pose above the base satisfies these leg lengths");
  }
  const EulerZyx e = EulerZyxFromQuaternion(fk.pose.q_BP);
  const double pose[6] = {fk.pose.p_BP_B.x(), fk.pose.p_BP_B.y(), fk.pose.p_BP_B.z(),
                          RadToDeg(e.roll_rad), RadToDeg(e.pitch_rad), RadToDeg(e.yaw_rad)};
  JsonValue out;
  out["pose"] = NumberArray(pose, 6);
  out["iterations"] = fk.iterations;
  out["residual_m"] = fk.residual_m;
  return out;
}

JsonValue Envelope(const ParsedArgs& args) {
  const StewartGeometry g = LoadGeometry(args);
  const MotionSpec spec = ParseMotion(args, /*with_amplitude=*/false);
  // The same default apex as `simulate`, campaigns and the rig's own envelope: 0.1 m above the
  // plate, where the device sits.
  Eigen::Vector3d pivot = rig::TestPointSpec().pivot_P;
  if (args.Has("pivot")) {
    const std::vector<double> p =
        args.NumberList("pivot", 3, Range{-10.0, 10.0, false, false, "m"}, "X,Y,Z in m");
    pivot = {p[0], p[1], p[2]};
  }
  const Status valid = ValidateMotion(spec);
  if (!valid.ok()) throw UsageError(valid.message());
  EnvelopeOptions options;
  options.every_limit = true;  // each limit's own maximum is reported
  const EnvelopeResult r = CapabilityEnvelope(g, spec, pivot, options);
  JsonValue out;
  out["max_cone_angle_deg"] = RadToDeg(r.max_amplitude_rad);
  out["limiting"] = std::string(EnvelopeLimitName(r.limiting));
  out["stroke_max_deg"] = RadToDeg(r.stroke_max_rad);
  out["leg_speed_max_deg"] = RadToDeg(r.leg_speed_max_rad);
  out["leg_acceleration_max_deg"] = RadToDeg(r.leg_acceleration_max_rad);
  out["pivot_m"] = NumberArray(pivot.data(), 3);
  return out;
}

// The envelope as a small table: each limit's own largest angle, the binding one marked.
std::string EnvelopeTable(const JsonValue& j) {
  TextTable table;
  table.AddColumn("limit", TextTable::Align::kLeft);
  table.AddColumn("max cone angle [°]");
  table.AddColumn("", TextTable::Align::kLeft);
  const std::string limiting = j.at("limiting").get<std::string>();
  for (const auto& [name, key] : {std::pair<const char*, const char*>{"stroke", "stroke_max_deg"},
                                  {"leg_speed", "leg_speed_max_deg"},
                                  {"leg_acceleration", "leg_acceleration_max_deg"}}) {
    table.AddRow({name, FormatFixed(j.at(key).get<double>(), 3), limiting == name ? "<- binds" : ""});
  }
  const JsonValue& pivot = j.at("pivot_m");
  std::string out = table.Render();
  out += "largest cone angle: " + FormatFixed(j.at("max_cone_angle_deg").get<double>(), 3) + "° (" + limiting +
         "), apex (pivot) at " + FormatFixed(pivot[0].get<double>(), 3) + ", " + FormatFixed(pivot[1].get<double>(), 3) +
         ", " + FormatFixed(pivot[2].get<double>(), 3) + " m in the platform frame\n";
  return out;
}

}  // namespace

std::vector<CommandSpec> KinematicsCommands() {
  std::vector<CommandSpec> commands;
  commands.push_back({"kinematics geometry",
                      "the platform geometry: joints [m], home height and leg limits",
                      {GeometryOption(), JsonOption()},
                      Geometry});
  commands.push_back(
      {"kinematics ik",
       "inverse kinematics: the six leg lengths [m] of a pose",
       {{"pose", "X,Y,Z,ROLL,PITCH,YAW",
         "platform pose: position of its centre in the base frame [m] and ZYX angles [deg] "
         "(home: 0,0,HOME_HEIGHT,0,0,0)"},
        GeometryOption(),
        JsonOption()},
       Ik});
  commands.push_back(
      {"kinematics fk",
       "forward kinematics: the pose of six leg lengths (Newton-Raphson from home)",
       {{"legs", "L1,L2,L3,L4,L5,L6", "leg lengths [m], each within the stroke"},
        GeometryOption(),
        JsonOption()},
       Fk});
  std::vector<OptionSpec> envelope_options = MotionOptions(false);
  envelope_options.push_back(
      {"pivot", "X,Y,Z", "the cone's apex in the platform frame [m] (default 0,0,0.1, as simulate and "
                         "campaigns: 0.1 m above the centre of the top plate)"});
  envelope_options.push_back(GeometryOption());
  envelope_options.push_back(JsonOption());
  commands.push_back({"kinematics envelope",
                      "the largest cone angle (or swing amplitude) [deg] the platform can run at a "
                      "frequency, and the limit that binds",
                      envelope_options, Envelope, "", EnvelopeTable});
  return commands;
}

}  // namespace conelab::cli
