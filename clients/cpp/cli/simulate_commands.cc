#include <cmath>

#include "clients/cpp/cli/commands.h"
#include "core/math/units.h"
#include "rig/simulation.h"

namespace conelab::cli {
namespace {

JsonValue AxisJson(const rig::AxisResult& a) {
  JsonValue out;
  out.Set("freq_hz", a.frequency_hz);
  out.Set("platform_amplitude_deg", RadToDeg(a.platform_amplitude_rad));
  out.Set("sensor_amplitude_deg", RadToDeg(a.sensor_amplitude_rad));
  out.Set("sensitivity_db", a.sensitivity_db);
  out.Set("phase_deg", RadToDeg(a.phase_rad));
  out.Set("relative_drift_pct_s", a.relative_drift_pct_s);
  out.Set("residual_rms_deg", RadToDeg(a.residual_rms_rad));
  out.Set("command_amplitude_deg", RadToDeg(a.command_amplitude_rad));
  out.Set("tracking_gain", a.tracking_gain);
  out.Set("tracking_phase_deg", RadToDeg(a.tracking_phase_rad));
  out.Set("platform_drift_deg_s", RadToDeg(a.platform_drift_rad_s));
  out.Set("sensor_drift_deg_s", RadToDeg(a.sensor_drift_rad_s));
  return out;
}

}  // namespace

JsonValue AxesJson(const rig::PointResult& r) {
  JsonValue axes = JsonValue::EmptyObject();
  if (r.roll) axes.Set("roll", AxisJson(*r.roll));
  if (r.pitch) axes.Set("pitch", AxisJson(*r.pitch));
  return axes;
}

DeviceProfile ParseDevice(const ParsedArgs& args, const std::string& fallback) {
  const std::string name = args.Optional("device").value_or(fallback);
  StatusOr<DeviceProfile> device = ParseDeviceProfile(name);
  if (!device.ok()) throw UsageError("--device: " + device.status().message());
  return *std::move(device);
}

uint64_t ParseSeed(const ParsedArgs& args) {
  if (!args.Has("seed")) return 1;
  const double seed = args.Number("seed", Range{0, 9007199254740991.0, false, false, ""},
                                  "random seed, a whole number");
  if (seed != std::floor(seed)) throw UsageError("--seed must be a whole number");
  return static_cast<uint64_t>(seed);
}

namespace {

JsonValue Simulate(const ParsedArgs& args) {
  rig::SimulatedPoint s;
  s.geometry = LoadGeometry(args);
  s.point.motion = ParseMotion(args, /*with_amplitude=*/true);
  if (args.Has("periods")) {
    const double periods = args.Number("periods", Range{1, 10000, false, false, ""},
                                       "whole periods analysed");
    if (periods != std::floor(periods)) throw UsageError("--periods must be a whole number");
    s.point.periods = static_cast<int>(periods);
  }
  if (args.Has("pivot")) {
    const std::vector<double> p =
        args.NumberList("pivot", 3, Range{-10.0, 10.0, false, false, "m"}, "X,Y,Z in m");
    s.point.pivot_P = {p[0], p[1], p[2]};
  }
  if (args.Has("settle")) {
    s.point.settle_s = args.Number("settle", Range{0, 3600, false, false, "s"}, "settle time");
  }
  s.device = ParseDevice(args, "bw-vg500");
  s.seed = ParseSeed(args);
  const Status valid = ValidateMotion(s.point.motion);
  if (!valid.ok()) throw UsageError(valid.message());
  const StatusOr<rig::PointResult> result = rig::RunSimulatedPoint(s);
  if (!result.ok()) {
    if (result.status().message().find("envelope") != std::string::npos) {
      throw UsageError("--cone-angle: " + result.status().message());
    }
    if (result.status().code() == StatusCode::kInvalidArgument ||
        result.status().code() == StatusCode::kOutOfRange) {
      throw UsageError(result.status().message());
    }
    throw std::runtime_error(result.status().ToString());
  }
  JsonValue out;
  out.Set("axes", AxesJson(*result));
  out.Set("device", s.device.name);
  out.Set("seed", static_cast<int64_t>(s.seed));
  out.Set("simulated_s", result->simulated_s);
  return out;
}

}  // namespace

OptionSpec DeviceOption() {
  return {"device", "PROFILE",
          "device under test: ideal | lowpass:fc=HZ | bw-vg500 | bw-vg500:filter=complementary | "
          "bw-vg500:filter=mahony (default bw-vg500)"};
}
OptionSpec SeedOption() {
  return {"seed", "S", "random seed of the simulation, a whole number (default 1)"};
}

std::vector<CommandSpec> SimulateCommands() {
  std::vector<OptionSpec> options = MotionOptions(true);
  options.push_back(DeviceOption());
  options.push_back({"periods", "N", "whole periods in the analysis window, >= 1 (default 5)"});
  options.push_back({"settle", "S", "settling time after the ramp-in [s] (default max(1 s, one "
                                    "period))"});
  options.push_back({"pivot", "X,Y,Z", "the cone's apex in the platform frame [m] (default "
                                       "0,0,0.1); the sensor is mounted there"});
  options.push_back(SeedOption());
  options.push_back(GeometryOption());
  options.push_back(JsonOption());
  return {{"simulate",
           "run one test point end to end on the digital twin and analyse it: per axis the "
           "platform and sensor amplitudes [deg], sensitivity [dB], phase [deg], relative drift "
           "[%/s], fit residual [deg]",
           options, Simulate}};
}

}  // namespace conelab::cli
