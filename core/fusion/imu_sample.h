// One sample of a tri-axis accelerometer and gyroscope in the sensor frame S: what the fusion
// filters consume and the IMU model (core/sensor/imu_model.h) produces. Here, with the fusion
// that reads it, so that sensor/ depends on fusion/ and not the other way round.
#pragma once

#include <Eigen/Core>

namespace conelab {

struct ImuSample {
  double t_s = 0.0;
  Eigen::Vector3d specific_force_m_s2 = Eigen::Vector3d::Zero();
  Eigen::Vector3d angular_rate_rad_s = Eigen::Vector3d::Zero();
};

}  // namespace conelab
