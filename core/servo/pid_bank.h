// N identical-structure PID controllers stepped in lockstep (one per leg or per axis), with
// output limits and anti-windup by conditional integration: an integrator stops integrating in
// the direction that would push a saturated output further. The derivative acts on the
// measurement (no kick on setpoint steps) through a first-order low-pass.
//
// Eigen arrays let the compiler vectorize across the N channels. Allocation-free; not
// thread-safe (one per control loop).
#pragma once

#include <Eigen/Core>

namespace conelab {

struct PidGains {
  double kp = 0.0;
  double ki = 0.0;                   // per second
  double kd = 0.0;                   // seconds
  double derivative_filter_s = 1e-3; // time constant of the derivative's low-pass
  double output_limit = 1e300;       // |output| <= output_limit
};

template <int N>
class PidBank {
 public:
  using Vec = Eigen::Array<double, N, 1>;

  PidBank() = default;
  explicit PidBank(const PidGains& gains) : gains_(gains) {}

  // One step of length dt_s. feedforward is added before the limit.
  Vec Step(const Vec& setpoint, const Vec& measurement, double dt_s, const Vec& feedforward) {
    const Vec error = setpoint - measurement;
    Vec output = gains_.kp * error + feedforward;
    if (gains_.kd != 0.0) {
      if (has_previous_) {
        const Vec raw = (previous_measurement_ - measurement) / dt_s;
        const double alpha = dt_s / (gains_.derivative_filter_s + dt_s);
        derivative_ += alpha * (raw - derivative_);
      }
      output += gains_.kd * derivative_;
    }
    previous_measurement_ = measurement;
    has_previous_ = true;
    const Vec candidate = integral_ + (gains_.ki * dt_s) * error;
    const Vec unclamped = output + candidate;
    const double limit = gains_.output_limit;
    const auto deepens = (unclamped > limit && error > 0.0) || (unclamped < -limit && error < 0.0);
    integral_ = deepens.select(integral_, candidate);
    return unclamped.min(limit).max(-limit);
  }

  // Preloads the integrators (e.g. with the current that holds a load at rest).
  void SetIntegral(const Vec& integral) { integral_ = integral; }
  const Vec& integral() const { return integral_; }
  const PidGains& gains() const { return gains_; }

 private:
  PidGains gains_;
  Vec integral_ = Vec::Zero();
  Vec derivative_ = Vec::Zero();
  Vec previous_measurement_ = Vec::Zero();
  bool has_previous_ = false;
};

}  // namespace conelab
