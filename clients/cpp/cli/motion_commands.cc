#include "clients/cpp/cli/commands.h"
#include "core/math/rotation.h"
#include "core/math/units.h"

namespace conelab::cli {
namespace {

JsonValue MotionSample(const ParsedArgs& args) {
  const MotionSpec spec = ParseMotion(args, /*with_amplitude=*/true);
  const double t_s = args.Number("t", Range{-1e9, 1e9, false, false, "s"}, "time");
  const Status valid = ValidateMotion(spec);
  if (!valid.ok()) throw UsageError(valid.message());
  const RotationSample sample = EvaluateMotion(spec, t_s);
  const Eigen::Quaterniond& q = sample.q_WB;
  const EulerZyx e = EulerZyxFromQuaternion(q);
  const double q_wxyz[4] = {q.w(), q.x(), q.y(), q.z()};
  const double w_deg_s[3] = {RadToDeg(sample.w_WB_W.x()), RadToDeg(sample.w_WB_W.y()),
                             RadToDeg(sample.w_WB_W.z())};
  JsonValue out;
  out["q"] = NumberArray(q_wxyz, 4);
  out["roll_deg"] = RadToDeg(e.roll_rad);
  out["pitch_deg"] = RadToDeg(e.pitch_rad);
  out["yaw_deg"] = RadToDeg(e.yaw_rad);
  out["tilt_deg"] = RadToDeg(TiltAngle(q));
  out["angular_velocity_deg_s"] = NumberArray(w_deg_s, 3);
  return out;
}

}  // namespace

std::vector<CommandSpec> MotionCommands() {
  std::vector<OptionSpec> options = MotionOptions(true);
  options.push_back({"t", "S", "time [s] at which to evaluate the motion (no ramp)"});
  options.push_back(GeometryOption());
  options.push_back(JsonOption());
  return {
      {"motion sample",
       "the orientation of a test motion at time t: quaternion [w,x,y,z] (Hamilton, body to "
       "world) and ZYX roll/pitch/yaw in degrees",
       options, MotionSample},
  };
}

}  // namespace conelab::cli
