#include <cmath>

#include "clients/cpp/cli/commands.h"
#include "core/math/units.h"
#include "proto/convert/geometry_convert.h"

namespace conelab::cli {
namespace {

Range FrequencyRange() { return Range{0.0, kMaxMotionFrequency_hz, true, false, "Hz"}; }
Range AmplitudeRange() { return Range{0.0, RadToDeg(kMaxConeAngle_rad), false, false, "deg"}; }
Range DeflectionRange() {
  const double k = RadToDeg(kMaxDeflectionAngle_rad);
  return Range{-k, k, false, false, "deg"};
}

}  // namespace

OptionSpec GeometryOption() {
  return {"geometry", "FILE",
          "platform geometry file (JSON of conelab.v1.StewartGeometry; default: the built-in "
          "laboratory hexapod)"};
}

OptionSpec JsonOption() { return {"json", "", "print one JSON object on stdout"}; }

std::vector<OptionSpec> MotionOptions(bool with_amplitude) {
  std::vector<OptionSpec> options = {
      {"motion", "KIND", "classical | attitude | dual | turntable"},
  };
  if (with_amplitude) {
    options.push_back({"cone-angle", "DEG",
                       "half-cone angle (tilt of the body z axis) [deg], in [0, 45]; classical, "
                       "attitude, dual"});
  }
  options.push_back({"freq", "HZ", "cone or swing frequency [Hz], in (0, 100]; classical, "
                                   "attitude, turntable"});
  options.push_back({"deflection-deg", "PHI,THETA,PSI",
                     "mount deflection about X, Y, Z [deg], each in [-10, 10]; attitude only "
                     "(R = Rz(psi) Ry(theta) Rx(phi))"});
  options.push_back({"freq-x", "HZ", "frequency of the X component [Hz], in (0, 100]; dual only"});
  options.push_back({"freq-y", "HZ", "frequency of the Y component [Hz], in (0, 100]; dual only"});
  options.push_back({"axis", "AXIS", "roll | pitch: the swing axis (x or y); turntable only"});
  options.push_back({"reversed", "", "the cone turns the other way (clockwise seen from above; a "
                                     "dual cone's Y component flips sign); cones only"});
  if (with_amplitude) {
    options.push_back(
        {"amplitude", "DEG", "swing amplitude A in A sin(2 pi f t) [deg], in [0, 45]; turntable "
                             "only"});
  }
  return options;
}

MotionSpec ParseMotion(const ParsedArgs& args, bool with_amplitude) {
  const std::string kind =
      args.Choice("motion", {"classical", "attitude", "dual", "turntable"}, "the motion");
  auto cone_angle = [&] {
    return with_amplitude ? DegToRad(args.Number("cone-angle", AmplitudeRange(),
                                                 "half-cone angle"))
                          : 0.0;
  };
  if (kind != "attitude") args.Forbid("deflection-deg", "applies to --motion attitude only");
  if (kind != "dual") {
    args.Forbid("freq-x", "applies to --motion dual only");
    args.Forbid("freq-y", "applies to --motion dual only");
  }
  if (kind == "turntable") args.Forbid("reversed", "applies to cones only");
  const bool reversed = args.Flag("reversed");
  if (kind != "turntable") {
    args.Forbid("axis", "applies to --motion turntable only");
    args.Forbid("amplitude", "applies to --motion turntable only (cones take --cone-angle)");
  }

  if (kind == "classical" || kind == "attitude") {
    ClassicalCone cone;
    cone.cone_angle_rad = cone_angle();
    cone.frequency_hz = args.Number("freq", FrequencyRange(), "cone frequency");
    cone.reversed = reversed;
    if (kind == "classical") return cone;
    AttitudeCone attitude;
    attitude.cone = cone;
    const std::vector<double> d =
        args.NumberList("deflection-deg", 3, DeflectionRange(), "PHI,THETA,PSI in deg");
    attitude.deflection = {DegToRad(d[0]), DegToRad(d[1]), DegToRad(d[2])};
    return attitude;
  }
  if (kind == "dual") {
    args.Forbid("freq", "does not apply to --motion dual (use --freq-x and --freq-y)");
    DualFrequencyCone dual;
    dual.cone_angle_rad = cone_angle();
    dual.frequency_x_hz = args.Number("freq-x", FrequencyRange(), "X frequency");
    dual.frequency_y_hz = args.Number("freq-y", FrequencyRange(), "Y frequency");
    dual.reversed = reversed;
    return dual;
  }
  args.Forbid("cone-angle", "does not apply to --motion turntable (use --amplitude)");
  TurntableSwing swing;
  swing.axis = args.Choice("axis", {"roll", "pitch"}, "swing axis") == "roll" ? SwingAxis::kRoll
                                                                              : SwingAxis::kPitch;
  if (with_amplitude) {
    swing.amplitude_rad = DegToRad(args.Number("amplitude", AmplitudeRange(), "swing amplitude"));
  }
  swing.frequency_hz = args.Number("freq", FrequencyRange(), "swing frequency");
  return swing;
}

StewartGeometry LoadGeometry(const ParsedArgs& args) {
  const std::optional<std::string> path = args.Optional("geometry");
  if (!path) return DefaultGeometry();
  StatusOr<StewartGeometry> geometry = LoadGeometryFile(*path);
  if (!geometry.ok()) throw UsageError("--geometry: " + geometry.status().message());
  return *std::move(geometry);
}

}  // namespace conelab::cli
