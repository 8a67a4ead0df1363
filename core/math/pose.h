// Pose of the platform frame P in the base frame B (core/math/frames.h): position of P's origin
// [m] and orientation, both expressed in B. Value type.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace conelab {

struct Pose {
  Eigen::Vector3d p_BP_B = Eigen::Vector3d::Zero();
  Eigen::Quaterniond q_BP = Eigen::Quaterniond::Identity();
};

// A pose with its time derivatives (of P in B, expressed in B).
struct PoseSample {
  Pose pose;
  Eigen::Vector3d v_BP_B = Eigen::Vector3d::Zero();     // linear velocity [m/s]
  Eigen::Vector3d a_BP_B = Eigen::Vector3d::Zero();     // linear acceleration [m/s^2]
  Eigen::Vector3d w_BP_B = Eigen::Vector3d::Zero();     // angular velocity [rad/s]
  Eigen::Vector3d wdot_BP_B = Eigen::Vector3d::Zero();  // angular acceleration [rad/s^2]
};

}  // namespace conelab
