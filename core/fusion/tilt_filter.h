// Fusion filters that estimate roll and pitch from a tri-axis accelerometer and gyroscope — the
// algorithm inside a MEMS inclinometer, which conical motion is designed to exercise.
//
//   KalmanTiltFilter        6-state extended Kalman filter: the up direction in the sensor frame
//                           (3) and the gyro bias (3), with an adaptive measurement noise that
//                           distrusts the accelerometer under dynamic acceleration.
//   ComplementaryTiltFilter Euler-angle rates from the gyro, blended with the accelerometer's
//                           tilt through a first-order complementary split at time constant tau.
//   MahonyTiltFilter        quaternion attitude with a proportional-integral correction from the
//                           accelerometer (Mahony, Hamel, Pflimlin 2008).
//
// Inputs are ImuSample (specific force [m/s^2], rate [rad/s], sensor frame S). Outputs are ZYX
// roll and pitch of S [rad]. Each filter starts levelled by its first accelerometer sample.
// Not thread-safe; one filter per device.
#pragma once

#include <memory>
#include <string>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "core/fusion/imu_sample.h"

namespace conelab {

struct TiltEstimate {
  double roll_rad = 0.0;
  double pitch_rad = 0.0;
};

class TiltFilter {
 public:
  virtual ~TiltFilter() = default;
  // One sensor sample; dt_s is the time since the previous one.
  virtual void Update(const ImuSample& sample, double dt_s) = 0;
  virtual TiltEstimate Tilt() const = 0;
};

// The tilt an accelerometer alone indicates (the specific force at rest points up).
TiltEstimate AccelerometerTilt(const Eigen::Vector3d& specific_force_S);

struct KalmanTiltParams {
  double gyro_noise_rad_s = 1e-3;          // per-sample 1-sigma of the rate noise
  double up_process_noise = 1e-6;          // extra random walk of the up vector [1/sqrt(s)]
  double bias_process_noise = 1e-5;        // bias random walk [rad/s/sqrt(s)]
  double accel_noise_m_s2 = 0.02;          // per-sample 1-sigma of the accelerometer
  double dynamic_accel_m_s2 = 0.3;         // expected non-gravitational acceleration, 1-sigma
  double adaptive_gain = 30.0;             // inflation of R per (| |f| - g | / g)
  double rate_gain = 0.0;                  // inflation of R per rad/s of rotation rate |w|
  double initial_bias_sigma_rad_s = 0.01;
};

class KalmanTiltFilter final : public TiltFilter {
 public:
  using Matrix6d = Eigen::Matrix<double, 6, 6>;
  explicit KalmanTiltFilter(const KalmanTiltParams& params);
  void Update(const ImuSample& sample, double dt_s) override;
  TiltEstimate Tilt() const override;

  const Eigen::Vector3d& up() const { return z_; }
  const Eigen::Vector3d& gyro_bias() const { return b_; }
  const Matrix6d& covariance() const { return P_; }

 private:
  KalmanTiltParams p_;
  Eigen::Vector3d z_ = Eigen::Vector3d::UnitZ();
  Eigen::Vector3d b_ = Eigen::Vector3d::Zero();
  Matrix6d P_ = Matrix6d::Zero();
  bool initialized_ = false;
};

struct ComplementaryTiltParams {
  double time_constant_s = 1.0;
};

class ComplementaryTiltFilter final : public TiltFilter {
 public:
  explicit ComplementaryTiltFilter(const ComplementaryTiltParams& params) : p_(params) {}
  void Update(const ImuSample& sample, double dt_s) override;
  TiltEstimate Tilt() const override { return tilt_; }

 private:
  ComplementaryTiltParams p_;
  TiltEstimate tilt_;
  bool initialized_ = false;
};

struct MahonyTiltParams {
  double kp = 1.0;   // [rad/s per unit error]
  double ki = 0.02;  // [rad/s^2 per unit error]
};

class MahonyTiltFilter final : public TiltFilter {
 public:
  explicit MahonyTiltFilter(const MahonyTiltParams& params) : p_(params) {}
  void Update(const ImuSample& sample, double dt_s) override;
  TiltEstimate Tilt() const override;

 private:
  MahonyTiltParams p_;
  Eigen::Quaterniond q_ = Eigen::Quaterniond::Identity();
  Eigen::Vector3d integral_ = Eigen::Vector3d::Zero();
  bool initialized_ = false;
};

}  // namespace conelab
