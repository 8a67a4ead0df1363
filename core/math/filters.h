// Discrete linear filters used by the device models.
//
//   FirstOrderLowPass: tau dy/dt = u - y, discretized exactly for an input that is linear between
//     samples (first-order hold), so a sampled sine comes out with the continuous filter's gain
//     1 / sqrt(1 + (f/fc)^2) and phase -atan(f/fc) to O((w dt)^2).
//   Biquad: a second-order section; SecondOrderLowPass designs one by the bilinear transform with
//     the natural frequency pre-warped (ButterworthLowPass2: damping 1/sqrt 2, the discrete
//     corner exactly fc).
//
// Vector-valued through Eigen arrays (one filter per channel). Not thread-safe.
#pragma once

#include <cmath>

#include <Eigen/Core>

namespace conelab {

template <int N>
class FirstOrderLowPass {
 public:
  using Vec = Eigen::Array<double, N, 1>;
  FirstOrderLowPass() = default;
  FirstOrderLowPass(double corner_hz, double sample_period_s) {
    const double tau = 1.0 / (6.283185307179586 * corner_hz);
    a_ = std::exp(-sample_period_s / tau);
    k_ = (tau / sample_period_s) * (1.0 - a_);
  }
  // Starts at rest at u (no transient).
  void Reset(const Vec& u) {
    y_ = u;
    u_ = u;
    initialized_ = true;
  }
  const Vec& Step(const Vec& u) {
    if (!initialized_) Reset(u);
    // y1 = a y0 + (1 - a) u0 + (u1 - u0) - (tau/dt)(1 - a)(u1 - u0)
    y_ = a_ * y_ + (1.0 - a_) * u_ + (1.0 - k_) * (u - u_);
    u_ = u;
    return y_;
  }
  const Vec& value() const { return y_; }

 private:
  double a_ = 0.0, k_ = 0.0;
  Vec y_ = Vec::Zero(), u_ = Vec::Zero();
  bool initialized_ = false;
};

struct BiquadCoefficients {
  double b0 = 1, b1 = 0, b2 = 0, a1 = 0, a2 = 0;  // a0 normalised to 1
};

// Second-order low-pass w_n^2 / (s^2 + w_n s / Q + w_n^2) by the bilinear transform with the
// natural frequency pre-warped, at sample rate fs; natural_hz < fs/2, Q > 0.
inline BiquadCoefficients LowPass2WithQ(double natural_hz, double q, double sample_rate_hz) {
  const double k = std::tan(3.141592653589793 * natural_hz / sample_rate_hz);
  const double norm = 1.0 / (1.0 + k / q + k * k);
  BiquadCoefficients c;
  c.b0 = k * k * norm;
  c.b1 = 2.0 * c.b0;
  c.b2 = c.b0;
  c.a1 = 2.0 * (k * k - 1.0) * norm;
  c.a2 = (1.0 - k / q + k * k) * norm;
  return c;
}

// The same with the damping zeta = 1 / (2 Q).
inline BiquadCoefficients SecondOrderLowPass(double natural_hz, double damping,
                                             double sample_rate_hz) {
  return LowPass2WithQ(natural_hz, 0.5 / damping, sample_rate_hz);
}

// Second-order Butterworth low-pass (Q = 1/sqrt 2: the corner fc is the -3 dB point).
inline BiquadCoefficients ButterworthLowPass2(double corner_hz, double sample_rate_hz) {
  return LowPass2WithQ(corner_hz, 0.7071067811865476, sample_rate_hz);
}

template <int N>
class Biquad {
 public:
  using Vec = Eigen::Array<double, N, 1>;
  Biquad() = default;
  explicit Biquad(const BiquadCoefficients& c) : c_(c) {}
  // Starts at rest at the DC value u (unit DC gain assumed).
  void Reset(const Vec& u) {
    // Transposed direct form II state at steady state for constant input u and output u.
    s1_ = u - c_.b0 * u;
    s2_ = c_.b2 * u - c_.a2 * u;
    initialized_ = true;
  }
  Vec Step(const Vec& u) {
    if (!initialized_) Reset(u);
    const Vec y = c_.b0 * u + s1_;
    s1_ = c_.b1 * u - c_.a1 * y + s2_;
    s2_ = c_.b2 * u - c_.a2 * y;
    return y;
  }

 private:
  BiquadCoefficients c_;
  Vec s1_ = Vec::Zero(), s2_ = Vec::Zero();
  bool initialized_ = false;
};

}  // namespace conelab
