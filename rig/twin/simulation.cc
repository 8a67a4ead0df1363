#include "rig/twin/simulation.h"

#include <cstdlib>
#include <string>

#include "core/common/format.h"
#include "core/math/units.h"
#include "core/servo/servo_axis.h"
#include "rig/rig.h"
#include "rig/twin/fault_injection.h"
#include "rig/twin/simulated_rig.h"

namespace conelab::rig {

double TurntableAmplitudeLimit(double frequency_hz) {
  return AxisAmplitudeLimit(DefaultTurntableActuator(), DefaultTurntableTuning(), frequency_hz);
}

Status CheckEnvelope(const StewartGeometry& geometry, const MotionSpec& motion,
                     const Eigen::Vector3d& pivot_P) {
  if (const auto* swing = std::get_if<TurntableSwing>(&motion)) {
    return CheckSwingAmplitude(*swing, TurntableAmplitudeLimit(swing->frequency_hz));
  }
  // One check at the requested amplitude; the whole envelope only to explain a refusal.
  const LimitCheck check = CheckSteadyStateLimits(geometry, motion, pivot_P);
  if (check.stroke_ok && check.speed_ok && check.acceleration_ok) return Status::Ok();
  const EnvelopeResult envelope = CapabilityEnvelope(geometry, motion, pivot_P);
  const double amplitude = MotionAmplitude(motion);
  return OutOfRange("cone angle " + FormatNumber(RadToDeg(amplitude)) +
                    " deg is beyond the platform's envelope at " +
                    FormatNumber(FastestFrequency(motion)) + " Hz: at most " +
                    FormatNumberDown(RadToDeg(envelope.max_amplitude_rad)) + " deg (limit: " +
                    std::string(EnvelopeLimitName(envelope.limiting)) + ")");
}

StatusOr<PointResult> RunSimulatedPoint(const SimulatedPoint& s, const PointObserver* observer) {
  CONELAB_RETURN_IF_ERROR(ValidateTestPoint(s.point));
  if (std::holds_alternative<TurntableSwing>(s.point.motion)) {
    CONELAB_RETURN_IF_ERROR(CheckEnvelope(s.geometry, s.point.motion, s.point.pivot_P));
    TurntableTwinConfig config;
    config.servo_rate_hz = s.servo_rate_hz;
    config.p_TS_T = s.sensor_offset_P;
    config.device = s.device;
    config.seed = s.seed;
    CONELAB_RETURN_IF_ERROR(ValidateTurntableTwin(config));
    SimulatedTurntableRig rig(config);
    return RunTurntablePoint(rig.turntable(), rig.inclinometer(), s.point, observer);
  }
  if (s.check_envelope) {
    CONELAB_RETURN_IF_ERROR(CheckEnvelope(s.geometry, s.point.motion, s.point.pivot_P));
  }
  StewartTwinConfig config;
  config.geometry = s.geometry;
  config.servo_rate_hz = s.servo_rate_hz;
  config.p_PS_P = s.point.pivot_P + s.sensor_offset_P;
  config.q_PS = MountRotation(s.point.motion);
  config.device = s.device;
  config.seed = s.seed;
  CONELAB_RETURN_IF_ERROR(ValidateStewartTwin(config));
  SimulatedStewartRig rig(config);
  if (!s.platform_fault) return RunStewartPoint(rig.platform(), rig.inclinometer(), s.point, observer);
  FaultInjectingPlatform faulty(&rig.platform());
  const double t = s.platform_fault->from_t_s;
  switch (s.platform_fault->kind) {
    case InjectedPlatformFault::Kind::kLegOffset: faulty.InjectLegOffset(0, 0.05, t); break;
    case InjectedPlatformFault::Kind::kReadFailure: faulty.FailReadsFrom(t); break;
    case InjectedPlatformFault::Kind::kFrozen: faulty.FreezeFrom(t); break;
    case InjectedPlatformFault::Kind::kCorrupt: faulty.CorruptFrom(t); break;
  }
  return RunStewartPoint(faulty, rig.inclinometer(), s.point, observer);
}

StatusOr<InjectedPlatformFault> ParsePlatformFault(std::string_view text) {
  const size_t at = text.find('@');
  const std::string_view kind = text.substr(0, at);
  InjectedPlatformFault f;
  if (kind == "leg-offset") {
    f.kind = InjectedPlatformFault::Kind::kLegOffset;
  } else if (kind == "read-failure") {
    f.kind = InjectedPlatformFault::Kind::kReadFailure;
  } else if (kind == "frozen") {
    f.kind = InjectedPlatformFault::Kind::kFrozen;
  } else if (kind == "corrupt") {
    f.kind = InjectedPlatformFault::Kind::kCorrupt;
  } else {
    return InvalidArgument("platform fault must be leg-offset, read-failure, frozen or corrupt, got '" +
                           std::string(kind) + "'");
  }
  if (at == std::string_view::npos) return InvalidArgument("platform fault needs @T (seconds)");
  const std::string time(text.substr(at + 1));
  char* end = nullptr;
  f.from_t_s = std::strtod(time.c_str(), &end);
  if (time.empty() || *end != '\0' || !(f.from_t_s >= 0.0 && f.from_t_s < 1e6)) {
    return InvalidArgument("platform fault time must be seconds >= 0, got '" + time + "'");
  }
  return f;
}

}  // namespace conelab::rig
