// Inverse and forward kinematics of a 6-6 Stewart platform (core/kinematics/stewart_geometry.h).
//
//   inverse:  L_i = | p_BP_B + R_BP b_i - a_i |                    (closed form)
//   forward:  the pose whose inverse kinematics gives measured L    (Newton-Raphson)
//
// The Jacobian J = dL/d[p; theta] has rows [n_i^T, (R b_i x n_i)^T], n_i the unit vector of leg i
// in B, for a pose perturbation p <- p + dp, R <- exp([dtheta x]) R (dtheta in B).
//
// All functions are pure and allocation-free; thread-safe.
#pragma once

#include <string_view>

#include <Eigen/Core>

#include "core/common/status.h"
#include "core/kinematics/stewart_geometry.h"
#include "core/math/pose.h"

namespace conelab {

using Matrix6d = Eigen::Matrix<double, 6, 6>;
using Vector6d = Eigen::Matrix<double, 6, 1>;

LegVector InverseKinematics(const StewartGeometry& geometry, const Pose& pose);

// Leg lengths with their first and second time derivatives for a moving pose.
struct LegMotion {
  LegVector length_m;
  LegVector speed_m_s;
  LegVector acceleration_m_s2;
};
LegMotion LegMotionOf(const StewartGeometry& geometry, const PoseSample& sample);

// dL/d[p; theta] at a pose (see the file comment).
Matrix6d LegJacobian(const StewartGeometry& geometry, const Pose& pose);

// True when the Jacobian at the pose is (numerically) singular.
bool IsSingular(const StewartGeometry& geometry, const Pose& pose);

// OK when every leg of the pose is within [leg_min_m, leg_max_m]; otherwise OUT_OF_RANGE naming
// the first leg outside, its length and the stroke.
Status CheckWorkspace(const StewartGeometry& geometry, const Pose& pose);

struct FkOptions {
  double tolerance_m = 1e-11;  // converged when every leg residual is below this
  int max_iterations = 25;
};

enum class FkStatus {
  kConverged,
  kIterationLimit,  // still above tolerance after max_iterations
  kDiverged,        // residual became non-finite or grew beyond any plausible pose
  kSingular,        // the Jacobian lost rank on the way
};
std::string_view FkStatusName(FkStatus status);

struct FkResult {
  FkStatus status = FkStatus::kDiverged;
  Pose pose;              // meaningful only when ok()
  int iterations = 0;     // Newton steps taken
  double residual_m = 0;  // max |L_i(pose) - L_i| at the end
  bool ok() const { return status == FkStatus::kConverged; }
};

// Newton-Raphson from `initial_guess` (warm start: the previous pose; cold: the home pose).
// Never returns a pose that does not reproduce `legs_m` to tolerance as converged.
FkResult ForwardKinematics(const StewartGeometry& geometry, const LegVector& legs_m,
                           const Pose& initial_guess, const FkOptions& options = {});

// A status for a failed solve: "forward kinematics diverged after 7 iterations (residual ...)".
Status FkFailureStatus(const FkResult& result);

}  // namespace conelab
