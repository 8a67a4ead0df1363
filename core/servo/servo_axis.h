// The servo axes of a motion rig: N electromechanical axes stepped in lockstep — the six legs of
// a Stewart platform (motor + ball screw, output in metres) or the two axes of a turntable (direct
// drive, output in radians).
//
// Each axis is a three-loop cascade, as in an industrial servo drive:
//   position loop (PID, at the servo cycle)  -> speed command   (limited to the axis speed)
//   speed loop    (PID, every speed_divider current steps) -> current command (limited)
//   current loop  (PID, at current_loop_hz) -> motor voltage   (limited to the bus voltage)
// driving the plant
//   L di/dt = V - R i - k_e w_m                          (armature; integrated exactly per step)
//   J_eq dv/dt = (k_t i) / n - b_v v - F_c sat(v / v_c) - F_load
//   dx/dt = v                                            (x output position, v = n w_m)
// where n is the transmission (output per motor radian: lead / 2 pi for a ball screw, 1 for a
// direct drive), J_eq = J_motor / n^2 + load mass (or inertia), F_c Coulomb friction with a small
// viscous band v_c, F_load a constant load (gravity on a leg). The encoder reports x quantized to
// its resolution; the speed loop sees the encoder's difference quotient through a low-pass.
//
// Units: output SI (m, m/s or rad, rad/s), A, V, ohm, H. Allocation-free after construction;
// not thread-safe.
#pragma once

#include <cmath>

#include <Eigen/Core>

#include "core/common/status.h"
#include "core/math/random.h"
#include "core/servo/pid_bank.h"

namespace conelab {

struct ActuatorParams {
  double torque_constant_nm_a = 0.0;   // k_t, also the back-EMF constant k_e [V s/rad]
  double resistance_ohm = 0.0;
  double inductance_h = 0.0;
  double current_max_a = 0.0;
  double voltage_max_v = 0.0;
  double transmission_per_rad = 0.0;   // n: output units per motor radian
  double equivalent_mass = 0.0;        // J_eq in output units: kg (linear) or kg m^2 (rotary)
  double viscous_friction = 0.0;       // b_v [N/(m/s)] or [N m/(rad/s)]
  double coulomb_friction = 0.0;       // F_c [N] or [N m]
  double coulomb_band = 1e-4;          // v_c: below it Coulomb friction is linear in v
  double load_force = 0.0;             // constant F_load [N] or [N m]
  double encoder_resolution = 0.0;     // one count, output units
  // Random force disturbance (friction ripple, vibration), 1-sigma, redrawn every servo cycle
  // [N or N m]; 0 = none. It makes replicates of a run differ as on a real rig.
  double force_disturbance = 0.0;
};

struct CascadeTuning {
  double current_loop_hz = 8000.0;
  int speed_divider = 2;               // speed loop at current_loop_hz / speed_divider
  double speed_filter_hz = 800.0;      // low-pass of the encoder-derived speed
  PidGains position;                   // output: speed command [output units/s]
  PidGains speed;                      // output: current command [A]
  PidGains current;                    // output: voltage [V]
  double velocity_feedforward = 0.0;   // fraction of the setpoint's velocity fed forward
};

// OK when every parameter is finite and positive where it must be.
Status ValidateServo(const ActuatorParams& actuator, const CascadeTuning& tuning,
                     double servo_period_s);

template <int N>
class ServoAxes {
 public:
  using Vec = Eigen::Array<double, N, 1>;

  // Axes at rest at `initial_position`, integrators preloaded to hold the constant load.
  ServoAxes(const ActuatorParams& actuator, const CascadeTuning& tuning, const Vec& initial_position,
            uint64_t seed = 1)
      : rng_(seed),
        a_(actuator),
        t_(tuning),
        position_loop_(tuning.position),
        speed_loop_(tuning.speed),
        current_loop_(tuning.current),
        x_(initial_position),
        encoder_(Quantize(initial_position)),
        previous_encoder_(encoder_) {
    const double force_per_amp = a_.torque_constant_nm_a / a_.transmission_per_rad;
    const Vec hold_current = Vec::Constant(a_.load_force / force_per_amp);
    i_ = hold_current;
    speed_loop_.SetIntegral(hold_current);
    current_loop_.SetIntegral(Vec::Constant(a_.resistance_ohm * hold_current(0)));
    const double dt = 1.0 / t_.current_loop_hz;
    speed_alpha_ = 1.0 - std::exp(-kTwoPiLocal * t_.speed_filter_hz * dt * t_.speed_divider);
    electrical_decay_ = std::exp(-dt * a_.resistance_ohm / a_.inductance_h);
  }

  // One servo cycle of length servo_period_s towards `setpoint` (with its velocity for the
  // feedforward). Runs servo_period_s * current_loop_hz current steps.
  void Step(const Vec& setpoint, const Vec& setpoint_velocity, double servo_period_s) {
    const Vec speed_command = position_loop_.Step(
        setpoint, encoder_, servo_period_s, t_.velocity_feedforward * setpoint_velocity);
    const double dt = 1.0 / t_.current_loop_hz;
    const int steps = static_cast<int>(std::lround(servo_period_s * t_.current_loop_hz));
    const double speed_dt = dt * t_.speed_divider;
    const double speed_alpha = speed_alpha_;
    const double electrical_decay = electrical_decay_;
    const double force_per_amp = a_.torque_constant_nm_a / a_.transmission_per_rad;
    const double back_emf_per_speed = force_per_amp;  // k_e w_m = (k_t / n) v with k_e = k_t
    Vec disturbance = Vec::Zero();
    if (a_.force_disturbance > 0.0) {
      for (int i = 0; i < N; ++i) disturbance[i] = a_.force_disturbance * rng_.Normal();
    }
    for (int k = 0; k < steps; ++k) {
      if (k % t_.speed_divider == 0) {
        const Vec raw_speed = (encoder_ - previous_encoder_) / speed_dt;
        previous_encoder_ = encoder_;
        speed_estimate_ += speed_alpha * (raw_speed - speed_estimate_);
        current_command_ = speed_loop_.Step(speed_command, speed_estimate_, speed_dt, Vec::Zero());
      }
      voltage_ = current_loop_.Step(current_command_, i_, dt, Vec::Zero());
      // Armature, exact for a voltage held over the step: i -> (V - e)/R with time constant L/R.
      const Vec back_emf = back_emf_per_speed * v_;
      const Vec i_inf = (voltage_ - back_emf) / a_.resistance_ohm;
      i_ = i_inf + (i_ - i_inf) * electrical_decay;
      // Mechanics, semi-implicit Euler (the mechanical time constants are >> dt).
      const Vec friction = a_.viscous_friction * v_ +
                           a_.coulomb_friction * (v_ / a_.coulomb_band).min(1.0).max(-1.0);
      const Vec force = force_per_amp * i_ - friction - a_.load_force + disturbance;
      v_ += (dt / a_.equivalent_mass) * force;
      x_ += dt * v_;
      encoder_ = Quantize(x_);
    }
  }

  const Vec& position() const { return x_; }          // true output position
  const Vec& velocity() const { return v_; }          // true output velocity
  const Vec& encoder() const { return encoder_; }     // measured (quantized) position
  const Vec& current() const { return i_; }           // armature current [A]
  const Vec& voltage() const { return voltage_; }     // last applied voltage [V]

 private:
  static constexpr double kTwoPiLocal = 6.283185307179586;

  Vec Quantize(const Vec& x) const {
    return (x / a_.encoder_resolution).floor() * a_.encoder_resolution;
  }

  Rng rng_;
  ActuatorParams a_;
  CascadeTuning t_;
  PidBank<N> position_loop_;
  PidBank<N> speed_loop_;
  PidBank<N> current_loop_;
  Vec x_;
  Vec v_ = Vec::Zero();
  Vec i_ = Vec::Zero();
  Vec voltage_ = Vec::Zero();
  Vec encoder_;
  Vec previous_encoder_;
  Vec speed_estimate_ = Vec::Zero();
  Vec current_command_ = Vec::Zero();
  double speed_alpha_ = 0.0;       // speed filter coefficient per speed-loop step
  double electrical_decay_ = 0.0;  // exp(-dt R / L) per current-loop step
};

// The built-in actuators: a leg of the default hexapod (brushless servo motor, 10 mm/rev ball
// screw, 12 kg of payload and leg per actuator) and a turntable axis (direct-drive torque motor).
// docs/servo.md derives their gains and gives the measured closed-loop bandwidths.
// The largest sinusoid amplitude an axis can follow at a frequency without saturating: limited by
// its speed (the position loop's output limit) and by the acceleration its current limit gives
// with a margin for friction and the loops' transients.
double AxisAmplitudeLimit(const ActuatorParams& actuator, const CascadeTuning& tuning,
                          double frequency_hz);

ActuatorParams DefaultLegActuator();
CascadeTuning DefaultLegTuning();
ActuatorParams DefaultTurntableActuator();
CascadeTuning DefaultTurntableTuning();

}  // namespace conelab
