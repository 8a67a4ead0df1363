#include "core/motion/motion.h"
#include "core/common/format.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "core/common/demand.h"
#include "core/math/jet.h"
#include "core/math/units.h"

namespace conelab {
namespace {

using internal::Jet2;

// A quaternion whose components are jets: q, qdot and qddot at once.
struct JetQuaternion {
  Jet2 w, x, y, z;
};

template <class... Ts>
struct Overloaded : Ts... {
  using Ts::operator()...;
};
template <class... Ts>
Overloaded(Ts...) -> Overloaded<Ts...>;  // clang 14 lacks C++20 aggregate deduction

// ---- The motions as functions of (time jet, amplitude jet). ----

// Paper eq. 5: q = [cos(a/2), sin(a/2) cos wt, sin(a/2) sin wt, 0].
JetQuaternion ClassicalQ(Jet2 t, Jet2 amplitude, double frequency_hz, bool reversed) {
  const Jet2 half = 0.5 * amplitude;
  const Jet2 phase = AngularFrequency(frequency_hz) * t;
  const Jet2 s = sin(half);
  return {cos(half), s * cos(phase), (reversed ? -1.0 : 1.0) * (s * sin(phase)), Jet2{}};
}

// Paper eq. 9: q = [sqrt(1 - s^2 (cos^2 w1 t + sin^2 w2 t)), s cos w1 t, s sin w2 t, 0].
JetQuaternion DualQ(Jet2 t, Jet2 amplitude, double frequency_x_hz, double frequency_y_hz,
                    bool reversed) {
  const Jet2 s = sin(0.5 * amplitude);
  const Jet2 x = s * cos(AngularFrequency(frequency_x_hz) * t);
  const Jet2 y = (reversed ? -1.0 : 1.0) * (s * sin(AngularFrequency(frequency_y_hz) * t));
  // 1 - x^2 - y^2 >= 1 - 2 sin^2(a/2) = cos a > 0 for a < 90 deg.
  return {sqrt(1.0 - (x * x + y * y)), x, y, Jet2{}};
}

JetQuaternion SwingQ(Jet2 t, Jet2 amplitude, const TurntableSwing& swing) {
  const Jet2 angle = amplitude * sin(AngularFrequency(swing.frequency_hz) * t);
  const Jet2 half = 0.5 * angle;
  const Jet2 s = sin(half);
  if (swing.axis == SwingAxis::kRoll) return {cos(half), s, Jet2{}, Jet2{}};
  return {cos(half), Jet2{}, s, Jet2{}};
}

Eigen::Quaterniond Value(const JetQuaternion& q) { return {q.w.v, q.x.v, q.y.v, q.z.v}; }
Eigen::Quaterniond FirstDerivative(const JetQuaternion& q) { return {q.w.d, q.x.d, q.y.d, q.z.d}; }
Eigen::Quaterniond SecondDerivative(const JetQuaternion& q) {
  return {q.w.dd, q.x.dd, q.y.dd, q.z.dd};
}

// With q unit: w_W = vec(2 qdot q*), and since qdot qdot* is real, wdot_W = vec(2 qddot q*).
RotationSample ToRotationSample(const Eigen::Quaterniond& q, const Eigen::Quaterniond& qdot,
                                const Eigen::Quaterniond& qddot) {
  RotationSample out;
  out.q_WB = q;
  out.w_WB_W = 2.0 * (qdot * q.conjugate()).vec();
  out.wdot_WB_W = 2.0 * (qddot * q.conjugate()).vec();
  return out;
}

RotationSample Evaluate(const MotionSpec& spec, Jet2 t, double amplitude_scale_v,
                        double amplitude_scale_d, double amplitude_scale_dd) {
  const double base = MotionAmplitude(spec);
  const Jet2 amplitude{base * amplitude_scale_v, base * amplitude_scale_d,
                       base * amplitude_scale_dd};
  return std::visit(
      Overloaded{
          [&](const ClassicalCone& m) {
            const JetQuaternion q = ClassicalQ(t, amplitude, m.frequency_hz, m.reversed);
            return ToRotationSample(Value(q), FirstDerivative(q), SecondDerivative(q));
          },
          [&](const AttitudeCone& m) {
            // Paper eq. 7: the deflection is a constant right factor, R_WS = R_WP R_PS.
            const JetQuaternion q = ClassicalQ(t, amplitude, m.cone.frequency_hz, m.cone.reversed);
            const Eigen::Quaterniond q_PS = QuaternionFromEulerZyx(m.deflection);
            return ToRotationSample(Value(q) * q_PS, FirstDerivative(q) * q_PS,
                                    SecondDerivative(q) * q_PS);
          },
          [&](const DualFrequencyCone& m) {
            const JetQuaternion q =
                DualQ(t, amplitude, m.frequency_x_hz, m.frequency_y_hz, m.reversed);
            return ToRotationSample(Value(q), FirstDerivative(q), SecondDerivative(q));
          },
          [&](const TurntableSwing& m) {
            const JetQuaternion q = SwingQ(t, amplitude, m);
            return ToRotationSample(Value(q), FirstDerivative(q), SecondDerivative(q));
          },
      },
      spec);
}


Status CheckRange(const char* name, double value, double lo, bool lo_open, double hi,
                  const char* unit) {
  const bool ok = std::isfinite(value) && (lo_open ? value > lo : value >= lo) && value <= hi;
  if (ok) return Status::Ok();
  return InvalidArgument(std::string(name) + " must be in " + (lo_open ? "(" : "[") + FormatNumber(lo) +
                         ", " + FormatNumber(hi) + "] " + unit + ", got " + FormatNumber(value));
}

Status CheckFrequency(const char* name, double value_hz) {
  return CheckRange(name, value_hz, 0.0, true, kMaxMotionFrequency_hz, "Hz");
}
Status CheckAmplitude(const char* name, double value_rad) {
  return CheckRange(name, value_rad, 0.0, false, kMaxConeAngle_rad, "rad");
}

}  // namespace

Status ValidateMotion(const MotionSpec& spec) {
  return std::visit(
      Overloaded{
          [](const ClassicalCone& m) {
            CONELAB_RETURN_IF_ERROR(CheckAmplitude("cone_angle_rad", m.cone_angle_rad));
            return CheckFrequency("frequency_hz", m.frequency_hz);
          },
          [](const AttitudeCone& m) {
            CONELAB_RETURN_IF_ERROR(CheckAmplitude("cone_angle_rad", m.cone.cone_angle_rad));
            CONELAB_RETURN_IF_ERROR(CheckFrequency("frequency_hz", m.cone.frequency_hz));
            const double k = kMaxDeflectionAngle_rad;
            CONELAB_RETURN_IF_ERROR(
                CheckRange("deflection.phi_rad", m.deflection.roll_rad, -k, false, k, "rad"));
            CONELAB_RETURN_IF_ERROR(
                CheckRange("deflection.theta_rad", m.deflection.pitch_rad, -k, false, k, "rad"));
            return CheckRange("deflection.psi_rad", m.deflection.yaw_rad, -k, false, k, "rad");
          },
          [](const DualFrequencyCone& m) {
            CONELAB_RETURN_IF_ERROR(CheckAmplitude("cone_angle_rad", m.cone_angle_rad));
            CONELAB_RETURN_IF_ERROR(CheckFrequency("frequency_x_hz", m.frequency_x_hz));
            return CheckFrequency("frequency_y_hz", m.frequency_y_hz);
          },
          [](const TurntableSwing& m) {
            CONELAB_RETURN_IF_ERROR(CheckAmplitude("amplitude_rad", m.amplitude_rad));
            return CheckFrequency("frequency_hz", m.frequency_hz);
          },
      },
      spec);
}

RotationSample EvaluateMotion(const MotionSpec& spec, double t_s) {
  return Evaluate(spec, Jet2::Variable(t_s), 1.0, 0.0, 0.0);
}

double MotionAmplitude(const MotionSpec& spec) {
  return std::visit(Overloaded{
                        [](const ClassicalCone& m) { return m.cone_angle_rad; },
                        [](const AttitudeCone& m) { return m.cone.cone_angle_rad; },
                        [](const DualFrequencyCone& m) { return m.cone_angle_rad; },
                        [](const TurntableSwing& m) { return m.amplitude_rad; },
                    },
                    spec);
}

MotionSpec WithAmplitude(const MotionSpec& spec, double amplitude_rad) {
  MotionSpec out = spec;
  std::visit(Overloaded{
                 [&](ClassicalCone& m) { m.cone_angle_rad = amplitude_rad; },
                 [&](AttitudeCone& m) { m.cone.cone_angle_rad = amplitude_rad; },
                 [&](DualFrequencyCone& m) { m.cone_angle_rad = amplitude_rad; },
                 [&](TurntableSwing& m) { m.amplitude_rad = amplitude_rad; },
             },
             out);
  return out;
}

MotionSpec PlatformMotion(const MotionSpec& spec) {
  if (const auto* attitude = std::get_if<AttitudeCone>(&spec)) return attitude->cone;
  return spec;
}

bool MotionReversed(const MotionSpec& spec) {
  return std::visit(Overloaded{[](const ClassicalCone& m) { return m.reversed; },
                               [](const AttitudeCone& m) { return m.cone.reversed; },
                               [](const DualFrequencyCone& m) { return m.reversed; },
                               [](const TurntableSwing&) { return false; }},
                    spec);
}

Eigen::Quaterniond MountRotation(const MotionSpec& spec) {
  if (const auto* attitude = std::get_if<AttitudeCone>(&spec)) {
    return QuaternionFromEulerZyx(attitude->deflection);
  }
  return Eigen::Quaterniond::Identity();
}

double SlowestFrequency(const MotionSpec& spec) {
  if (const auto* dual = std::get_if<DualFrequencyCone>(&spec)) {
    return std::min(dual->frequency_x_hz, dual->frequency_y_hz);
  }
  return FastestFrequency(spec);
}

double FastestFrequency(const MotionSpec& spec) {
  return std::visit(Overloaded{
                        [](const ClassicalCone& m) { return m.frequency_hz; },
                        [](const AttitudeCone& m) { return m.cone.frequency_hz; },
                        [](const DualFrequencyCone& m) {
                          return std::max(m.frequency_x_hz, m.frequency_y_hz);
                        },
                        [](const TurntableSwing& m) { return m.frequency_hz; },
                    },
                    spec);
}

double SmoothStep(double u) {
  if (u <= 0.0) return 0.0;
  if (u >= 1.0) return 1.0;
  return u * u * u * (10.0 + u * (-15.0 + 6.0 * u));
}

namespace {

// The envelope e(t) as a jet. SmoothStep' = 30 u^2 (1-u)^2, SmoothStep'' = 60 u (1-u) (1-2u).
Jet2 EnvelopeJet(const RampTiming& timing, double t_s) {
  const double hold_end = timing.ramp_in_s + timing.hold_s;
  if (t_s <= 0.0 || t_s >= timing.total_s()) return Jet2{};
  if (t_s < timing.ramp_in_s) {
    const double T = timing.ramp_in_s, u = t_s / T;
    return {SmoothStep(u), 30.0 * u * u * (1 - u) * (1 - u) / T,
            60.0 * u * (1 - u) * (1 - 2 * u) / (T * T)};
  }
  if (t_s <= hold_end) return Jet2::Constant(1.0);
  const double T = timing.ramp_out_s, u = (timing.total_s() - t_s) / T;
  return {SmoothStep(u), -30.0 * u * u * (1 - u) * (1 - u) / T,
          60.0 * u * (1 - u) * (1 - 2 * u) / (T * T)};
}

}  // namespace

MotionProgram::MotionProgram(MotionSpec spec, RampTiming timing)
    : spec_(std::move(spec)), timing_(timing) {
  CONELAB_DEMAND(ValidateMotion(spec_).ok());
  CONELAB_DEMAND(std::isfinite(timing_.total_s()));
  CONELAB_DEMAND(timing_.ramp_in_s >= 0.0 && timing_.hold_s >= 0.0 && timing_.ramp_out_s >= 0.0);
}

namespace {

// After an early stop at t0 the planned envelope is multiplied by a decay g(t) = SmoothStep((t0 +
// T - t) / T): e(t) = e_plan(t) g(t). g, g' and g'' are 1, 0, 0 at t0, so the envelope stays
// continuous to its second derivative from any phase (ramp-in, hold, ramp-out) — a stop adds no
// jerk impulse, and the spline through the program sees no kink. 0 <= e <= e_plan, so a stop never
// exceeds the amplitude the plan reached or would have reached.
Jet2 StoppedEnvelopeJet(const RampTiming& timing, double t0, double T, double t_s) {
  if (t_s >= t0 + T) return Jet2{};
  const double u = (t0 + T - t_s) / T;
  const Jet2 decay{SmoothStep(u), -30.0 * u * u * (1 - u) * (1 - u) / T,
                   60.0 * u * (1 - u) * (1 - 2 * u) / (T * T)};
  return EnvelopeJet(timing, t_s) * decay;
}

}  // namespace

double MotionProgram::BeginRampOut(double t_s) {
  if (!stop_s_ && t_s < timing_.total_s()) stop_s_ = t_s;
  return end_s();
}

double MotionProgram::end_s() const {
  return stop_s_ ? std::min(*stop_s_ + timing_.ramp_out_s, timing_.total_s()) : timing_.total_s();
}

Jet2 MotionProgram::EnvelopeAt(double t_s) const {
  if (stop_s_ && t_s >= *stop_s_) {
    if (timing_.ramp_out_s <= 0.0) return Jet2{};
    return StoppedEnvelopeJet(timing_, *stop_s_, timing_.ramp_out_s, t_s);
  }
  return EnvelopeJet(timing_, t_s);
}

double MotionProgram::Envelope(double t_s) const { return EnvelopeAt(t_s).v; }

RotationSample MotionProgram::Evaluate(double t_s) const {
  const Jet2 e = EnvelopeAt(t_s);
  if (e.v == 0.0 && e.d == 0.0 && e.dd == 0.0) {
    // At home: only the constant mount rotation remains.
    RotationSample home;
    home.q_WB = MountRotation(spec_);
    return home;
  }
  return conelab::Evaluate(spec_, Jet2::Variable(t_s), e.v, e.d, e.dd);
}

}  // namespace conelab
