#include "core/fusion/tilt_filter.h"

#include <cmath>

#include "core/math/rotation.h"
#include "core/math/units.h"

namespace conelab {

TiltEstimate AccelerometerTilt(const Eigen::Vector3d& f) {
  return {std::atan2(f.y(), f.z()), std::atan2(-f.x(), std::hypot(f.y(), f.z()))};
}

namespace {

// The up direction z_S (third row of R_WS) -> ZYX roll and pitch.
TiltEstimate TiltOfUp(const Eigen::Vector3d& z) {
  return {std::atan2(z.y(), z.z()), std::atan2(-z.x(), std::hypot(z.y(), z.z()))};
}

Eigen::Quaterniond QuaternionFromTilt(const TiltEstimate& t) {
  return QuaternionFromEulerZyx({t.roll_rad, t.pitch_rad, 0.0});
}

}  // namespace

// ---- Kalman ----
//
// State x = [z; b]: z the world's up direction seen in S (unit), b the gyro bias. With the
// corrected rate w = w_m - b the up vector obeys dz/dt = -w x z (a world-fixed vector seen from a
// rotating frame), so
//   F = I + dt [[-[w x], -[z x]], [0, 0]],   z+ = exp(-[w dt x]) z  (exact rotation).
// The accelerometer measures f = g z + a_dyn + n: H = [g I, 0], R = (s_a^2 + s_dyn^2) I, inflated
// by (1 + k | |f| - g | / g)^2 when the specific force's magnitude betrays dynamic acceleration.
// Covariance updates use the Joseph form and are symmetrised, so P stays symmetric PSD.

KalmanTiltFilter::KalmanTiltFilter(const KalmanTiltParams& params) : p_(params) {}

void KalmanTiltFilter::Update(const ImuSample& s, double dt) {
  const double g = kStandardGravity_m_s2;
  const Eigen::Vector3d& f = s.specific_force_m_s2;
  if (!initialized_) {
    const double norm = f.norm();
    z_ = norm > 0.0 ? Eigen::Vector3d(f / norm) : Eigen::Vector3d::UnitZ();
    P_.setZero();
    P_.topLeftCorner<3, 3>() = Eigen::Matrix3d::Identity() * 1e-4;
    P_.bottomRightCorner<3, 3>() =
        Eigen::Matrix3d::Identity() * (p_.initial_bias_sigma_rad_s * p_.initial_bias_sigma_rad_s);
    initialized_ = true;
    return;
  }
  // Predict. F = [[A, B], [0, I]] with A = I - dt [w x], B = -dt [z x]; propagate P blockwise
  // (3x3 products instead of 6x6 ones).
  const Eigen::Vector3d w = s.angular_rate_rad_s - b_;
  const Eigen::Matrix3d A = Eigen::Matrix3d::Identity() - dt * Skew(w);
  const Eigen::Matrix3d z_cross = Skew(z_);
  const Eigen::Matrix3d B = -dt * z_cross;
  z_ = QuaternionExp(-dt * w) * z_;
  const Eigen::Matrix3d Pzz = P_.topLeftCorner<3, 3>();
  const Eigen::Matrix3d Pzb = P_.topRightCorner<3, 3>();
  const Eigen::Matrix3d Pbb = P_.bottomRightCorner<3, 3>();
  const Eigen::Matrix3d new_zb = A * Pzb + B * Pbb;
  const double sg = p_.gyro_noise_rad_s * dt;
  Eigen::Matrix3d new_zz = A * Pzz * A.transpose() + A * Pzb * B.transpose() +
                           B * Pzb.transpose() * A.transpose() + B * Pbb * B.transpose() +
                           sg * sg * (z_cross * z_cross.transpose());
  new_zz.diagonal().array() += p_.up_process_noise * p_.up_process_noise * dt;
  P_.topLeftCorner<3, 3>() = new_zz;
  P_.topRightCorner<3, 3>() = new_zb;
  P_.bottomLeftCorner<3, 3>() = new_zb.transpose();
  P_.bottomRightCorner<3, 3>().diagonal().array() +=
      p_.bias_process_noise * p_.bias_process_noise * dt;

  // Update with the accelerometer.
  const double mismatch = std::fabs(f.norm() - g) / g;
  // A dynamic inclinometer trusts its gyros more while it turns (w is the bias-corrected rate).
  const double inflation = 1.0 + p_.adaptive_gain * mismatch + p_.rate_gain * w.norm();
  const double r = (p_.accel_noise_m_s2 * p_.accel_noise_m_s2 +
                    p_.dynamic_accel_m_s2 * p_.dynamic_accel_m_s2) * inflation * inflation;
  // H = [g I, 0]: S = g^2 P_zz + R, K = P H' S^-1.
  const Eigen::Matrix3d S = g * g * P_.topLeftCorner<3, 3>() + r * Eigen::Matrix3d::Identity();
  const Eigen::Matrix<double, 6, 3> PHt = g * P_.leftCols<3>();
  const Eigen::Matrix<double, 6, 3> K = PHt * S.inverse();
  const Eigen::Vector3d innovation = f - g * z_;
  const Eigen::Matrix<double, 6, 1> dx = K * innovation;
  z_ += dx.head<3>();
  z_.normalize();
  b_ += dx.tail<3>();
  Matrix6d IKH = Matrix6d::Identity();
  IKH.leftCols<3>() -= g * K;
  P_ = IKH * P_ * IKH.transpose() + r * K * K.transpose();
  P_ = 0.5 * (P_ + P_.transpose());
}

TiltEstimate KalmanTiltFilter::Tilt() const { return TiltOfUp(z_); }

// ---- Complementary ----

void ComplementaryTiltFilter::Update(const ImuSample& s, double dt) {
  const TiltEstimate accel = AccelerometerTilt(s.specific_force_m_s2);
  if (!initialized_) {
    tilt_ = accel;
    initialized_ = true;
    return;
  }
  const Eigen::Vector3d& w = s.angular_rate_rad_s;
  const double sr = std::sin(tilt_.roll_rad), cr = std::cos(tilt_.roll_rad);
  const double tp = std::tan(tilt_.pitch_rad);
  const double roll_rate = w.x() + (w.y() * sr + w.z() * cr) * tp;
  const double pitch_rate = w.y() * cr - w.z() * sr;
  const double k = dt / (p_.time_constant_s + dt);
  const double roll_gyro = tilt_.roll_rad + roll_rate * dt;
  const double pitch_gyro = tilt_.pitch_rad + pitch_rate * dt;
  // Blend on the circle for roll (it wraps at +-pi).
  tilt_.roll_rad = roll_gyro + k * std::remainder(accel.roll_rad - roll_gyro, kTwoPi);
  tilt_.pitch_rad = pitch_gyro + k * (accel.pitch_rad - pitch_gyro);
}

// ---- Mahony ----

void MahonyTiltFilter::Update(const ImuSample& s, double dt) {
  const Eigen::Vector3d& f = s.specific_force_m_s2;
  if (!initialized_) {
    q_ = QuaternionFromTilt(AccelerometerTilt(f));
    initialized_ = true;
    return;
  }
  Eigen::Vector3d w = s.angular_rate_rad_s;
  const double norm = f.norm();
  if (norm > 0.0) {
    const Eigen::Vector3d up_estimate = q_.conjugate() * Eigen::Vector3d::UnitZ();
    const Eigen::Vector3d error = (f / norm).cross(up_estimate);
    integral_ += p_.ki * dt * error;
    w += p_.kp * error + integral_;
  }
  q_ = (q_ * QuaternionExp(dt * w)).normalized();
}

TiltEstimate MahonyTiltFilter::Tilt() const {
  const EulerZyx e = EulerZyxFromQuaternion(q_);
  return {e.roll_rad, e.pitch_rad};
}

}  // namespace conelab
