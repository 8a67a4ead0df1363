// Jet2: a scalar carried with its first and second time derivatives (forward-mode automatic
// differentiation truncated at order two). The motions are written once as functions of time in
// Jet2 arithmetic, so their angular velocity and acceleration are exact derivatives of the very
// formula that gives the orientation — no finite differences, no hand-derived series to drift
// out of sync with the model.
//
// Internal to core; header-only; values, thread-safe.
#pragma once

#include <cmath>

namespace conelab::internal {

struct Jet2 {
  double v = 0.0;   // value
  double d = 0.0;   // first derivative
  double dd = 0.0;  // second derivative

  static constexpr Jet2 Constant(double value) { return {value, 0.0, 0.0}; }
  static constexpr Jet2 Variable(double value) { return {value, 1.0, 0.0}; }
};

inline Jet2 operator+(Jet2 a, Jet2 b) { return {a.v + b.v, a.d + b.d, a.dd + b.dd}; }
inline Jet2 operator-(Jet2 a, Jet2 b) { return {a.v - b.v, a.d - b.d, a.dd - b.dd}; }
inline Jet2 operator-(Jet2 a) { return {-a.v, -a.d, -a.dd}; }
inline Jet2 operator*(Jet2 a, Jet2 b) {
  return {a.v * b.v, a.d * b.v + a.v * b.d, a.dd * b.v + 2.0 * a.d * b.d + a.v * b.dd};
}
inline Jet2 operator*(double k, Jet2 a) { return {k * a.v, k * a.d, k * a.dd}; }
inline Jet2 operator*(Jet2 a, double k) { return k * a; }
inline Jet2 operator+(Jet2 a, double k) { return {a.v + k, a.d, a.dd}; }
inline Jet2 operator-(double k, Jet2 a) { return {k - a.v, -a.d, -a.dd}; }

inline Jet2 sin(Jet2 a) {
  const double s = std::sin(a.v), c = std::cos(a.v);
  return {s, c * a.d, c * a.dd - s * a.d * a.d};
}
inline Jet2 cos(Jet2 a) {
  const double s = std::sin(a.v), c = std::cos(a.v);
  return {c, -s * a.d, -s * a.dd - c * a.d * a.d};
}
// Requires a.v > 0.
inline Jet2 sqrt(Jet2 a) {
  const double r = std::sqrt(a.v);
  const double dr = a.d / (2.0 * r);
  return {r, dr, (a.dd - 2.0 * dr * dr) / (2.0 * r)};
}

}  // namespace conelab::internal
