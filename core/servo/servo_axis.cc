#include "core/servo/servo_axis.h"

#include <string>

#include "core/common/format.h"
#include "core/math/units.h"

namespace conelab {
namespace {

Status CheckPositive(const char* name, double value) {
  if (std::isfinite(value) && value > 0.0) return Status::Ok();
  return InvalidArgument(std::string(name) + " must be a finite number > 0, got " +
                         FormatNumber(value));
}

Status CheckNonNegative(const char* name, double value) {
  if (std::isfinite(value) && value >= 0.0) return Status::Ok();
  return InvalidArgument(std::string(name) + " must be a finite number >= 0, got " +
                         FormatNumber(value));
}

// PI gains that place a loop's bandwidth at `bandwidth_hz` for a plant 1 / (mass s): kp = mass w,
// ki = kp w / ratio (the integrator corner a `ratio` below the crossover).
PidGains LoopGains(double plant_gain_inverse, double bandwidth_hz, double ratio, double limit) {
  PidGains g;
  const double w = AngularFrequency(bandwidth_hz);
  g.kp = plant_gain_inverse * w;
  g.ki = g.kp * w / ratio;
  g.output_limit = limit;
  return g;
}

}  // namespace

Status ValidateServo(const ActuatorParams& a, const CascadeTuning& t, double servo_period_s) {
  CONELAB_RETURN_IF_ERROR(CheckPositive("torque_constant_nm_a", a.torque_constant_nm_a));
  CONELAB_RETURN_IF_ERROR(CheckPositive("resistance_ohm", a.resistance_ohm));
  CONELAB_RETURN_IF_ERROR(CheckPositive("inductance_h", a.inductance_h));
  CONELAB_RETURN_IF_ERROR(CheckPositive("current_max_a", a.current_max_a));
  CONELAB_RETURN_IF_ERROR(CheckPositive("voltage_max_v", a.voltage_max_v));
  CONELAB_RETURN_IF_ERROR(CheckPositive("transmission_per_rad", a.transmission_per_rad));
  CONELAB_RETURN_IF_ERROR(CheckPositive("equivalent_mass", a.equivalent_mass));
  CONELAB_RETURN_IF_ERROR(CheckNonNegative("viscous_friction", a.viscous_friction));
  CONELAB_RETURN_IF_ERROR(CheckNonNegative("coulomb_friction", a.coulomb_friction));
  CONELAB_RETURN_IF_ERROR(CheckPositive("coulomb_band", a.coulomb_band));
  CONELAB_RETURN_IF_ERROR(CheckPositive("encoder_resolution", a.encoder_resolution));
  CONELAB_RETURN_IF_ERROR(CheckNonNegative("force_disturbance", a.force_disturbance));
  if (!std::isfinite(a.load_force)) return InvalidArgument("load_force must be finite");
  CONELAB_RETURN_IF_ERROR(CheckPositive("current_loop_hz", t.current_loop_hz));
  CONELAB_RETURN_IF_ERROR(CheckPositive("speed_filter_hz", t.speed_filter_hz));
  if (t.speed_divider < 1) return InvalidArgument("speed_divider must be >= 1");
  CONELAB_RETURN_IF_ERROR(CheckPositive("servo_period_s", servo_period_s));
  const double steps = servo_period_s * t.current_loop_hz;
  if (std::fabs(steps - std::round(steps)) > 1e-9 || steps < 1.0) {
    return InvalidArgument("the servo period " + FormatNumber(servo_period_s) +
                           " s must be a whole number of current-loop steps (current_loop_hz = " +
                           FormatNumber(t.current_loop_hz) + ")");
  }
  return Status::Ok();
}

double AxisAmplitudeLimit(const ActuatorParams& a, const CascadeTuning& t, double frequency_hz) {
  const double w = AngularFrequency(frequency_hz);
  const double speed_limit = t.position.output_limit / w;
  const double force = 0.6 * a.current_max_a * a.torque_constant_nm_a / a.transmission_per_rad -
                       std::fabs(a.load_force) - a.coulomb_friction;
  const double acceleration_limit = std::max(0.0, force) / a.equivalent_mass / (w * w);
  return std::min(speed_limit, acceleration_limit);
}

ActuatorParams DefaultLegActuator() {
  ActuatorParams a;
  a.torque_constant_nm_a = 0.30;
  a.resistance_ohm = 1.2;
  a.inductance_h = 2.5e-3;
  a.current_max_a = 20.0;
  a.voltage_max_v = 160.0;
  a.transmission_per_rad = 0.010 / kTwoPi;  // 10 mm lead
  // Rotor + screw 1.5e-4 kg m^2 reflected through the screw (J / n^2 = 59.2 kg) + 12 kg moving.
  const double n = a.transmission_per_rad;
  a.equivalent_mass = 1.5e-4 / (n * n) + 12.0;
  a.viscous_friction = 40.0;      // N per m/s
  a.coulomb_friction = 15.0;      // N
  a.coulomb_band = 1e-4;          // m/s
  a.load_force = 12.0 * kStandardGravity_m_s2;  // the leg carries its share of the payload
  a.encoder_resolution = 0.010 / 131072.0;      // 17-bit rotary encoder on a 10 mm lead: 76 nm
  a.force_disturbance = 3.0;                    // N, friction ripple of screw and joints
  return a;
}

// A cascade for an actuator: the current loop at `current_hz` (PI cancelling the armature pole),
// the speed loop at `speed_hz` (integrator a factor 8 below), the position loop P at
// `position_hz`, limited to `speed_limit`, with a fraction `feedforward` of the setpoint velocity.
CascadeTuning TuneCascade(const ActuatorParams& a, double current_hz, double speed_hz,
                          double position_hz, double speed_limit, double feedforward) {
  CascadeTuning t;
  t.current_loop_hz = 8000.0;
  t.speed_divider = 2;
  t.speed_filter_hz = 800.0;
  t.current = LoopGains(a.inductance_h, current_hz, 1.0, a.voltage_max_v);
  t.current.ki = a.resistance_ohm * AngularFrequency(current_hz);
  const double force_per_amp = a.torque_constant_nm_a / a.transmission_per_rad;
  t.speed = LoopGains(a.equivalent_mass / force_per_amp, speed_hz, 8.0, a.current_max_a);
  t.position.kp = AngularFrequency(position_hz);
  t.position.output_limit = speed_limit;
  t.velocity_feedforward = feedforward;
  return t;
}

CascadeTuning DefaultLegTuning() {
  // Position loop 6 Hz without feedforward: the platform shows the servo lag the paper describes.
  return TuneCascade(DefaultLegActuator(), 600.0, 60.0, 6.0, 0.6, 0.0);
}

ActuatorParams DefaultTurntableActuator() {
  ActuatorParams a;
  a.torque_constant_nm_a = 2.0;    // direct-drive torque motor
  a.resistance_ohm = 2.5;
  a.inductance_h = 8e-3;
  a.current_max_a = 30.0;
  a.voltage_max_v = 300.0;
  a.transmission_per_rad = 1.0;    // direct drive
  a.equivalent_mass = 0.35;        // kg m^2: table, fixture and rotor
  a.viscous_friction = 0.05;       // N m per rad/s
  a.coulomb_friction = 0.2;        // N m
  a.coulomb_band = 1e-3;           // rad/s
  a.load_force = 0.0;              // balanced axis
  a.encoder_resolution = kTwoPi / 16777216.0;  // 24-bit absolute encoder: 0.077 arcsec
  a.force_disturbance = 0.01;                  // N m, cogging and bearing ripple
  return a;
}

CascadeTuning DefaultTurntableTuning() {
  // A precision turntable tracks with full feedforward: wide bandwidth, nearly no lag.
  return TuneCascade(DefaultTurntableActuator(), 600.0, 80.0, 15.0, 6.0, 1.0);
}

}  // namespace conelab
