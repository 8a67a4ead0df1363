// Units at the edges. Inside conelab everything is SI: metres, seconds, radians, hertz.
// Degrees exist only at the edges (CLI, protobuf, JSON, reports), and they are converted here,
// in one place, with a full-precision pi — never with an ad-hoc 3.14159 / 180.
#pragma once

#include <numbers>

namespace conelab {

inline constexpr double kPi = std::numbers::pi;
inline constexpr double kTwoPi = 2.0 * std::numbers::pi;
// Standard gravity [m/s^2] (CGPM 1901).
inline constexpr double kStandardGravity_m_s2 = 9.80665;

constexpr double DegToRad(double angle_deg) { return angle_deg * (kPi / 180.0); }
constexpr double RadToDeg(double angle_rad) { return angle_rad * (180.0 / kPi); }
// Angular frequency [rad/s] of a frequency [Hz].
constexpr double AngularFrequency(double frequency_hz) { return kTwoPi * frequency_hz; }

}  // namespace conelab
