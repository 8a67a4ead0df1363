// The test motions of the paper: rotations of a body frame relative to the world, each a pure
// function of time.
//
//   classical cone (paper eqs. 1-5):   q(t) = [cos(a/2), sin(a/2) cos wt, sin(a/2) sin wt, 0]
//   attitude cone (eqs. 6-7):          R_WS(t) = R(q_classical(t)) * Rz(psi) Ry(theta) Rx(phi)
//   dual-frequency cone (eqs. 8-9):    q(t) = [sqrt(1 - s^2 (cos^2 w1 t + sin^2 w2 t)),
//                                              s cos w1 t, s sin w2 t, 0],  s = sin(a/2)
//   turntable swing:                   angle(t) = A sin(2 pi f t) about x (roll) or y (pitch)
//   a reversed cone turns the other way: w (w2) -> -w in the sine (the y component).
//
// a is the half-cone angle (the tilt of the body z axis), w = 2 pi f. Quaternions are Hamilton,
// [w, x, y, z], active body -> world (core/math/frames.h). Every motion gives orientation,
// angular velocity and angular acceleration; the derivatives are exact (core/math/jet.h).
//
// A MotionProgram wraps a motion in a smooth ramp envelope — the amplitude grows from zero with a
// quintic smoothstep, holds, and decays to zero — so a real execution starts and ends at the home
// pose with zero velocity and acceleration, and bounded jerk.
//
// Everything here is SI (radians, hertz, seconds). Values; thread-safe.
#pragma once

#include <optional>
#include <variant>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "core/common/status.h"
#include "core/math/jet.h"
#include "core/math/rotation.h"

namespace conelab {

// Valid parameter ranges of the motion models (the platform's own limits are tighter: see
// core/kinematics/envelope.h).
inline constexpr double kMaxConeAngle_rad = 0.7853981633974483;    // 45 deg
inline constexpr double kMaxMotionFrequency_hz = 100.0;
inline constexpr double kMaxDeflectionAngle_rad = 0.17453292519943295;  // 10 deg

struct ClassicalCone {
  double cone_angle_rad = 0.0;  // half-cone angle a, [0, kMaxConeAngle_rad]
  double frequency_hz = 0.0;    // (0, kMaxMotionFrequency_hz]
  // The tilt direction turns the other way (clockwise seen from above: w -> -w, the y
  // component's sign flips): the coning rate w (1 - cos a) reverses, a mechanism probe.
  bool reversed = false;
};

// The classical cone seen by a sensor mounted with a small deflection (installation error)
// R_PS = Rz(psi) Ry(theta) Rx(phi): phi = deflection.roll_rad (about X), theta = pitch, psi = yaw.
struct AttitudeCone {
  ClassicalCone cone;
  EulerZyx deflection;
};

struct DualFrequencyCone {
  double cone_angle_rad = 0.0;
  double frequency_x_hz = 0.0;  // of the X (roll-producing) component
  double frequency_y_hz = 0.0;  // of the Y component
  bool reversed = false;        // the Y component's sign flipped (as ClassicalCone::reversed)
};

enum class SwingAxis { kRoll, kPitch };  // rotation about x or y

struct TurntableSwing {
  SwingAxis axis = SwingAxis::kRoll;
  double amplitude_rad = 0.0;  // [0, kMaxConeAngle_rad]
  double frequency_hz = 0.0;
};

using MotionSpec = std::variant<ClassicalCone, AttitudeCone, DualFrequencyCone, TurntableSwing>;

// Orientation of a moving frame B in W at one instant, with its exact derivatives.
struct RotationSample {
  Eigen::Quaterniond q_WB = Eigen::Quaterniond::Identity();
  Eigen::Vector3d w_WB_W = Eigen::Vector3d::Zero();     // angular velocity [rad/s], in W
  Eigen::Vector3d wdot_WB_W = Eigen::Vector3d::Zero();  // angular acceleration [rad/s^2], in W
};

// OK when every parameter is finite and within the model's range; otherwise INVALID_ARGUMENT
// naming the parameter (SI units) and its range.
Status ValidateMotion(const MotionSpec& spec);

// The pure model value at time t [s] (no ramp). Requires ValidateMotion(spec).ok().
RotationSample EvaluateMotion(const MotionSpec& spec, double t_s);

// The motion's amplitude (cone angle or swing amplitude) [rad], and the same motion with another.
double MotionAmplitude(const MotionSpec& spec);
MotionSpec WithAmplitude(const MotionSpec& spec, double amplitude_rad);

// The rotation the platform itself must perform: the attitude cone's platform draws the
// classical cone (the deflection lives in the mount); every other motion is unchanged.
MotionSpec PlatformMotion(const MotionSpec& spec);

// True for a cone that turns the other way (ClassicalCone::reversed).
bool MotionReversed(const MotionSpec& spec);

// The mount orientation R_PS the motion implies (the attitude deflection; identity otherwise).
Eigen::Quaterniond MountRotation(const MotionSpec& spec);

// The lowest and highest frequency content of the motion [Hz].
double SlowestFrequency(const MotionSpec& spec);
double FastestFrequency(const MotionSpec& spec);

// The quintic smoothstep 10u^3 - 15u^4 + 6u^5 on [0, 1] (0 below, 1 above).
double SmoothStep(double u);

struct RampTiming {
  double ramp_in_s = 0.0;
  double hold_s = 0.0;
  double ramp_out_s = 0.0;
  double total_s() const { return ramp_in_s + hold_s + ramp_out_s; }
};

// A motion inside its ramp envelope: amplitude(t) = A * e(t), e rising 0 -> 1 over ramp_in,
// 1 during hold, falling 1 -> 0 over ramp_out; home (identity) before 0 and after total_s().
class MotionProgram {
 public:
  // Requires ValidateMotion(spec).ok() and non-negative, finite durations.
  MotionProgram(MotionSpec spec, RampTiming timing);

  const MotionSpec& spec() const { return spec_; }
  const RampTiming& timing() const { return timing_; }

  // The envelope e(t) in [0, 1].
  double Envelope(double t_s) const;
  RotationSample Evaluate(double t_s) const;

  // Stops early: from t_s the planned envelope is multiplied by a smooth decay to zero over
  // ramp_out_s, from whatever phase the motion is in (e, e' and e'' stay continuous, and e never
  // exceeds the plan's). Returns the time the motion is home.
  double BeginRampOut(double t_s);
  // The time the motion is home (total_s(), or earlier after BeginRampOut).
  double end_s() const;

 private:
  internal::Jet2 EnvelopeAt(double t_s) const;

  MotionSpec spec_;
  RampTiming timing_;
  std::optional<double> stop_s_;
};

}  // namespace conelab
