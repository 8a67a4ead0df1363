#include "rig/simulation.h"

#include <string>

#include "core/common/format.h"
#include "core/math/units.h"
#include "core/servo/servo_axis.h"
#include "rig/simulated_rig.h"

namespace conelab::rig {

Status CheckEnvelope(const StewartGeometry& geometry, const MotionSpec& motion,
                     const Eigen::Vector3d& pivot_P) {
  if (const auto* swing = std::get_if<TurntableSwing>(&motion)) {
    const double limit = AxisAmplitudeLimit(DefaultTurntableActuator(), DefaultTurntableTuning(),
                                            swing->frequency_hz);
    if (swing->amplitude_rad <= limit) return Status::Ok();
    return OutOfRange("swing amplitude " + FormatNumber(RadToDeg(swing->amplitude_rad)) +
                      " deg is beyond the turntable's capability at " +
                      FormatNumber(swing->frequency_hz) + " Hz: at most " +
                      FormatNumber(RadToDeg(limit)) + " deg (limit: axis speed and torque)");
  }
  // One check at the requested amplitude; the whole envelope only to explain a refusal.
  const LimitCheck check = CheckSteadyStateLimits(geometry, motion, pivot_P);
  if (check.stroke_ok && check.speed_ok && check.acceleration_ok) return Status::Ok();
  const EnvelopeResult envelope = CapabilityEnvelope(geometry, motion, pivot_P);
  const double amplitude = MotionAmplitude(motion);
  return OutOfRange("cone angle " + FormatNumber(RadToDeg(amplitude)) +
                    " deg is beyond the platform's envelope at " +
                    FormatNumber(FastestFrequency(motion)) + " Hz: at most " +
                    FormatNumber(RadToDeg(envelope.max_amplitude_rad)) + " deg (limit: " +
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
  return RunStewartPoint(rig.platform(), rig.inclinometer(), s.point, observer);
}

}  // namespace conelab::rig
