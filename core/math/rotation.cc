#include "core/math/rotation.h"

#include <algorithm>
#include <cmath>

namespace conelab {

Eigen::Matrix3d RotationX(double angle_rad) {
  const double c = std::cos(angle_rad), s = std::sin(angle_rad);
  Eigen::Matrix3d R;
  R << 1, 0, 0, 0, c, -s, 0, s, c;
  return R;
}

Eigen::Matrix3d RotationY(double angle_rad) {
  const double c = std::cos(angle_rad), s = std::sin(angle_rad);
  Eigen::Matrix3d R;
  R << c, 0, s, 0, 1, 0, -s, 0, c;
  return R;
}

Eigen::Matrix3d RotationZ(double angle_rad) {
  const double c = std::cos(angle_rad), s = std::sin(angle_rad);
  Eigen::Matrix3d R;
  R << c, -s, 0, s, c, 0, 0, 0, 1;
  return R;
}

Eigen::Matrix3d RotationFromEulerZyx(const EulerZyx& e) {
  return RotationZ(e.yaw_rad) * RotationY(e.pitch_rad) * RotationX(e.roll_rad);
}

Eigen::Quaterniond QuaternionFromEulerZyx(const EulerZyx& e) {
  const Eigen::Quaterniond qz(Eigen::AngleAxisd(e.yaw_rad, Eigen::Vector3d::UnitZ()));
  const Eigen::Quaterniond qy(Eigen::AngleAxisd(e.pitch_rad, Eigen::Vector3d::UnitY()));
  const Eigen::Quaterniond qx(Eigen::AngleAxisd(e.roll_rad, Eigen::Vector3d::UnitX()));
  return qz * qy * qx;
}

EulerZyx EulerZyxFromRotation(const Eigen::Matrix3d& R) {
  EulerZyx e;
  e.roll_rad = std::atan2(R(2, 1), R(2, 2));
  e.pitch_rad = -std::asin(std::clamp(R(2, 0), -1.0, 1.0));
  e.yaw_rad = std::atan2(R(1, 0), R(0, 0));
  return e;
}

EulerZyx EulerZyxFromQuaternion(const Eigen::Quaterniond& q) {
  return EulerZyxFromRotation(q.toRotationMatrix());
}

Eigen::Quaterniond QuaternionExp(const Eigen::Vector3d& v) {
  const double angle = v.norm();
  // sin(angle/2)/angle, with its Taylor series near zero (error < 1e-20 below 1e-4 rad).
  const double half_sinc = angle < 1e-4 ? 0.5 - angle * angle / 48.0
                                        : std::sin(0.5 * angle) / angle;
  return Eigen::Quaterniond(std::cos(0.5 * angle), half_sinc * v.x(), half_sinc * v.y(),
                            half_sinc * v.z());
}

Eigen::Vector3d QuaternionLog(const Eigen::Quaterniond& q_in) {
  const Eigen::Quaterniond q = q_in.w() < 0.0 ? Eigen::Quaterniond(-q_in.coeffs()) : q_in;
  const double s = q.vec().norm();
  // angle = 2 atan2(s, w); rotation vector = angle * vec / s, with the series near zero.
  const double scale = s < 1e-8 ? 2.0 / q.w() : 2.0 * std::atan2(s, q.w()) / s;
  return scale * q.vec();
}

double TiltAngle(const Eigen::Quaterniond& q_WB) {
  // z_B expressed in W is the third column of R_WB; its z component is 1 - 2(x^2 + y^2).
  // atan2 of |(x, y) part| keeps full precision for tiny tilts (acos would not).
  const Eigen::Vector3d z_B_W = q_WB.toRotationMatrix().col(2);
  return std::atan2(std::hypot(z_B_W.x(), z_B_W.y()), z_B_W.z());
}

Eigen::Matrix3d Skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d S;
  S << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return S;
}

}  // namespace conelab
