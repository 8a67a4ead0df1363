// The platform pose of a rotation about a pivot (the cone's apex). On a Stewart platform the tip
// of the cone is not fixed: it is a parameter (paper, section 3). The platform rotates by R(t)
// about the pivot point C, which is fixed in the base: with the pivot at p_PC_P in the platform
// frame (at home, where R = I and P's origin is at p_home_B),
//
//   R_BP(t) = R(t),   p_BP_B(t) = p_home_B + (I - R(t)) p_PC_P,
//
// so C's base position p_home_B + p_PC_P never moves. Velocity and acceleration follow exactly:
// v = -w x (R p_PC_P), a = -(wdot x (R p_PC_P) + w x (w x (R p_PC_P))).
#pragma once

#include <Eigen/Core>

#include "core/math/pose.h"
#include "core/motion/motion.h"

namespace conelab {

PoseSample PoseAboutPivot(const RotationSample& rotation, const Eigen::Vector3d& p_home_B,
                          const Eigen::Vector3d& p_PC_P);

}  // namespace conelab
