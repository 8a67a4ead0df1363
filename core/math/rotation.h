// Rotation helpers: ZYX Euler angles, elementary rotations, the exponential map and the tilt of a
// frame. Conventions are those of core/math/frames.h. Pure functions; thread-safe.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace conelab {

// Roll, pitch, yaw [rad] of R = Rz(yaw) Ry(pitch) Rx(roll).
struct EulerZyx {
  double roll_rad = 0.0;
  double pitch_rad = 0.0;
  double yaw_rad = 0.0;
};

Eigen::Matrix3d RotationX(double angle_rad);
Eigen::Matrix3d RotationY(double angle_rad);
Eigen::Matrix3d RotationZ(double angle_rad);

// R = Rz(yaw) Ry(pitch) Rx(roll).
Eigen::Matrix3d RotationFromEulerZyx(const EulerZyx& euler);
Eigen::Quaterniond QuaternionFromEulerZyx(const EulerZyx& euler);

// Inverse of RotationFromEulerZyx; pitch in [-pi/2, pi/2] (the asin argument is clamped so a
// rounding error never produces a NaN at the gimbal-lock boundary).
EulerZyx EulerZyxFromRotation(const Eigen::Matrix3d& R);
EulerZyx EulerZyxFromQuaternion(const Eigen::Quaterniond& q);

// exp([v x]) as a unit quaternion: rotation by |v| about v / |v| (exact, stable near zero).
Eigen::Quaterniond QuaternionExp(const Eigen::Vector3d& rotation_vector);

// log(q) as a rotation vector (inverse of QuaternionExp), for the shorter of q and -q.
Eigen::Vector3d QuaternionLog(const Eigen::Quaterniond& q);

// The tilt of a frame: the angle between its z axis and the world z axis [rad], in [0, pi].
double TiltAngle(const Eigen::Quaterniond& q_WB);

// [v x], the cross-product matrix.
Eigen::Matrix3d Skew(const Eigen::Vector3d& v);

}  // namespace conelab
