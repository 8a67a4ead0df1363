#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>

#include "clients/cpp/cli/results_json.h"
#include "clients/cpp/cli/commands.h"
#include "core/common/format.h"
#include "core/math/rotation.h"
#include "core/math/units.h"
#include "proto/convert/results_convert.h"
#include "rig/plan.h"
#include "rig/twin/simulation.h"

namespace conelab::cli {
namespace {

// One run's axis, converted to degrees at the same edge the server uses (AxisResultMessage).
JsonValue AxisJson(const v1::AxisResult& a) {
  JsonValue out;
  out["freq_hz"] = a.freq_hz();
  out["platform_amplitude_deg"] = a.platform_amplitude_deg();
  out["sensor_amplitude_deg"] = a.sensor_amplitude_deg();
  out["sensitivity_db"] = a.sensitivity_db();
  out["phase_deg"] = a.phase_deg();
  out["relative_drift_pct_s"] = a.relative_drift_pct_s();
  out["residual_rms_deg"] = a.residual_rms_deg();
  out["command_amplitude_deg"] = a.command_amplitude_deg();
  out["tracking_gain"] = a.tracking_gain();
  out["tracking_phase_deg"] = a.tracking_phase_deg();
  out["platform_drift_deg_s"] = a.platform_drift_deg_s();
  out["sensor_drift_deg_s"] = a.sensor_drift_deg_s();
  AddUncertainties(a, &out);
  return out;
}

}  // namespace

JsonValue AxesJson(const rig::PointResult& r) {
  JsonValue axes = JsonValue::object();
  if (r.roll) axes["roll"] = AxisJson(AxisResultMessage("roll", 0, *r.roll));
  if (r.pitch) axes["pitch"] = AxisJson(AxisResultMessage("pitch", 0, *r.pitch));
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
  return static_cast<uint64_t>(args.WholeNumber(
      "seed", Range{0, 9007199254740991.0, false, false, ""}, "random seed, a whole number"));
}

namespace {

// The --trace CSV: one row per servo cycle ("platform") and per device reading ("tilt"), angles
// in degrees, lengths in metres, time in seconds on the rig's clock.
class TraceWriter {
 public:
  explicit TraceWriter(const std::string& path) : file_(std::fopen(path.c_str(), "w")) {
    if (file_ == nullptr) throw UsageError("--trace: cannot write '" + path + "'");
    std::fputs("stream,t_s,cmd_x_m,cmd_y_m,cmd_z_m,cmd_roll_deg,cmd_pitch_deg,cmd_yaw_deg,"
                "act_x_m,act_y_m,act_z_m,act_roll_deg,act_pitch_deg,act_yaw_deg,"
                "cmd_leg1_m,cmd_leg2_m,cmd_leg3_m,cmd_leg4_m,cmd_leg5_m,cmd_leg6_m,"
                "leg1_m,leg2_m,leg3_m,leg4_m,leg5_m,leg6_m,sensor_roll_deg,sensor_pitch_deg\n",
                file_);
  }
  ~TraceWriter() {
    if (file_ != nullptr) std::fclose(file_);
  }
  rig::PointObserver Observer() {
    rig::PointObserver o;
    o.on_cycle = [this](const rig::CycleSample& c) {
      std::fprintf(file_, "platform,%.6f", c.t_s);
      for (const Pose* p : {&c.commanded, &c.actual}) {
        const EulerZyx e = EulerZyxFromQuaternion(p->q_BP);
        std::fprintf(file_, ",%.9f,%.9f,%.9f,%.9f,%.9f,%.9f", p->p_BP_B.x(), p->p_BP_B.y(),
                     p->p_BP_B.z(), RadToDeg(e.roll_rad), RadToDeg(e.pitch_rad),
                     RadToDeg(e.yaw_rad));
      }
      for (const LegVector* legs : {&c.commanded_legs_m, &c.measured_legs_m}) {
        for (int i = 0; i < kLegCount; ++i) std::fprintf(file_, ",%.9f", (*legs)[i]);
      }
      std::fputs(",,\n", file_);
    };
    o.on_tilt = [this](const TiltReading& r) {
      std::fprintf(file_, "tilt,%.6f,,,,,,,,,,,,,,,,,,,,,,,,,%.9f,%.9f\n", r.t_s,
                   RadToDeg(r.roll_rad), RadToDeg(r.pitch_rad));
    };
    return o;
  }
  bool Close() {
    const bool ok = std::fclose(file_) == 0;
    file_ = nullptr;
    return ok;
  }

 private:
  std::FILE* file_;
};

JsonValue Simulate(const ParsedArgs& args) {
  rig::SimulatedPoint s;
  s.geometry = LoadGeometry(args);
  if (args.Has("servo-rate")) {
    s.servo_rate_hz = args.Number("servo-rate", Range{100, 8000, false, false, "Hz"},
                                  "servo cycle rate; 8 kHz must be a whole multiple");
    const double steps = 8000.0 / s.servo_rate_hz;
    if (std::fabs(steps - std::round(steps)) > 1e-9) {
      throw UsageError("--servo-rate must divide the drives' 8000 Hz current loop (e.g. 500, "
                       "1000, 2000, 4000), got " + FormatNumber(s.servo_rate_hz));
    }
  }
  if (args.Has("sensor-offset")) {
    const std::vector<double> o =
        args.NumberList("sensor-offset", 3, Range{-1.0, 1.0, false, false, "m"}, "X,Y,Z in m");
    s.sensor_offset_P = {o[0], o[1], o[2]};
  }
  s.point.motion = ParseMotion(args, /*with_amplitude=*/true);
  if (RadToDeg(MotionAmplitude(s.point.motion)) < kMinAmplitude_deg) {
    throw UsageError("the amplitude (--cone-angle or --amplitude) of a measurement must be at least " +
                     FormatNumber(kMinAmplitude_deg) + " deg (the smallest measurable), in [" +
                     FormatNumber(kMinAmplitude_deg) + ", 45] deg");
  }
  if (args.Has("periods") && args.Has("window")) {
    throw UsageError("give --periods or --window, not both");
  }
  s.point.periods = rig::DefaultWindowPeriods(SlowestFrequency(s.point.motion));
  if (args.Has("periods")) {
    s.point.periods = static_cast<int>(
        args.WholeNumber("periods", Range{1, 10000, false, false, ""}, "whole periods analysed"));
  }
  if (args.Has("window")) {
    // Whole periods of the slowest component covering the window (the fit needs whole periods).
    const double window_s = args.Number("window", Range{0, 36000, true, false, "s"}, "analysis window");
    const double periods = std::ceil(window_s * SlowestFrequency(s.point.motion) - 1e-9);
    if (!(periods <= 10000)) {
      throw UsageError("--window " + FormatNumber(window_s) +
                       " s is more than 10000 periods of the motion's slowest component (at most " +
                       FormatNumber(10000.0 / SlowestFrequency(s.point.motion)) + " s here)");
    }
    s.point.periods = std::max(1, static_cast<int>(periods));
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
  rig::ResolveSettle(rig::DeviceUnderTest{s.device.name, s.device}, &s.point);
  std::unique_ptr<TraceWriter> trace;
  rig::PointObserver observer;
  if (args.Has("trace")) {
    trace = std::make_unique<TraceWriter>(*args.Optional("trace"));
    observer = trace->Observer();
  }
  const StatusOr<rig::PointResult> result = rig::RunSimulatedPoint(s, trace ? &observer : nullptr);
  if (trace && !trace->Close()) throw std::runtime_error("--trace: write failed");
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
  out["axes"] = AxesJson(*result);
  out["device"] = s.device.name;
  out["seed"] = static_cast<int64_t>(s.seed);
  out["pivot_m"] = NumberArray(s.point.pivot_P.data(), 3);
  out["simulated_s"] = result->simulated_s;
  // The drift protocol: where the analysis window starts and how long it is.
  const rig::Timeline timeline = rig::TimelineOf(s.point);
  out["settle_s"] = timeline.settle_s;
  out["window_s"] = timeline.window_s;
  return out;
}

}  // namespace

OptionSpec DeviceOption() {
  return {"device", "PROFILE",
          "device under test: ideal | ideal:cross=C | lowpass:fc=HZ | lowpass2:fn=HZ,zeta=Z | "
          "bw-vg500 | bw-vg500:filter=complementary | bw-vg500:filter=mahony (default bw-vg500)"};
}
OptionSpec SeedOption() {
  return {"seed", "S", "random seed of the simulation, a whole number (default 1)"};
}

std::vector<CommandSpec> SimulateCommands() {
  std::vector<OptionSpec> options = MotionOptions(true);
  options.push_back(DeviceOption());
  options.push_back({"periods", "N", "whole periods in the analysis window, in [1, 10000] (default: those covering 10 s, at least 3)"});
  options.push_back({"window", "S", "analysis window [s], in (0, 36000], rounded up to whole "
                                    "periods of the slowest component (instead of --periods)"});
  options.push_back({"settle", "S", "settling time after the ramp-in [s], in [0, 3600] (default "
                                    "5 of the device's filter time constants, at least 1 s and one "
                                    "period: 72.3 s for bw-vg500)"});
  options.push_back({"pivot", "X,Y,Z", "the cone's apex in the platform frame [m] (default "
                                       "0,0,0.1); the sensor is mounted there"});
  options.push_back({"sensor-offset", "X,Y,Z", "the device's offset from the cone's apex in the "
                                               "platform frame [m] (default 0,0,0)"});
  options.push_back({"servo-rate", "HZ", "servo cycle rate [Hz] (default 1000; the drives' "
                                         "8 kHz current loop must be a whole multiple)"});
  options.push_back({"trace", "FILE", "write every servo cycle (commanded and actual pose, leg "
                                      "commands and encoder lengths) and every device reading "
                                      "to a CSV file"});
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
