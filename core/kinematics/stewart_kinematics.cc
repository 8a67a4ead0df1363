#include "core/kinematics/stewart_kinematics.h"
#include "core/common/format.h"

#include <cmath>
#include <string>

#include <Eigen/LU>

#include "core/math/rotation.h"

namespace conelab {
namespace {


// Legs (d_i = p + R b_i - a_i) and R b_i at a pose, in B.
struct LegVectors {
  std::array<Eigen::Vector3d, kLegCount> d;
  std::array<Eigen::Vector3d, kLegCount> r;  // R b_i
};

inline void ComputeLegVectors(const StewartGeometry& g, const Eigen::Matrix3d& R,
                              const Eigen::Vector3d& p, LegVectors* out) {
  for (size_t i = 0; i < kLegCount; ++i) {
    out->r[i] = R * g.p_PB_P[i];
    out->d[i] = p + out->r[i] - g.p_BA_B[i];
  }
}

inline void FillJacobian(const LegVectors& legs, const LegVector& lengths, Matrix6d* J) {
  for (int i = 0; i < kLegCount; ++i) {
    const size_t k = static_cast<size_t>(i);
    const Eigen::Vector3d n = legs.d[k] / lengths[i];
    J->block<1, 3>(i, 0) = n.transpose();
    J->block<1, 3>(i, 3) = legs.r[k].cross(n).transpose();
  }
}

// Ratio of the smallest to the largest pivot of the LU: a cheap rank test.
inline double PivotRatio(const Eigen::PartialPivLU<Matrix6d>& lu) {
  const Vector6d pivots = lu.matrixLU().diagonal().cwiseAbs();
  return pivots.minCoeff() / pivots.maxCoeff();
}

constexpr double kSingularPivotRatio = 1e-10;

}  // namespace

LegVector InverseKinematics(const StewartGeometry& g, const Pose& pose) {
  const Eigen::Matrix3d R = pose.q_BP.toRotationMatrix();
  LegVector legs;
  for (int i = 0; i < kLegCount; ++i) {
    const size_t k = static_cast<size_t>(i);
    legs[i] = (pose.p_BP_B + R * g.p_PB_P[k] - g.p_BA_B[k]).norm();
  }
  return legs;
}

LegMotion LegMotionOf(const StewartGeometry& g, const PoseSample& s) {
  const Eigen::Matrix3d R = s.pose.q_BP.toRotationMatrix();
  LegMotion out;
  for (int i = 0; i < kLegCount; ++i) {
    const size_t k = static_cast<size_t>(i);
    const Eigen::Vector3d r = R * g.p_PB_P[k];
    const Eigen::Vector3d d = s.pose.p_BP_B + r - g.p_BA_B[k];
    const Eigen::Vector3d ddot = s.v_BP_B + s.w_BP_B.cross(r);
    const Eigen::Vector3d dddot =
        s.a_BP_B + s.wdot_BP_B.cross(r) + s.w_BP_B.cross(s.w_BP_B.cross(r));
    const double L = d.norm();
    const double Ldot = d.dot(ddot) / L;
    out.length_m[i] = L;
    out.speed_m_s[i] = Ldot;
    out.acceleration_m_s2[i] = (ddot.squaredNorm() + d.dot(dddot) - Ldot * Ldot) / L;
  }
  return out;
}

Matrix6d LegJacobian(const StewartGeometry& g, const Pose& pose) {
  LegVectors legs;
  ComputeLegVectors(g, pose.q_BP.toRotationMatrix(), pose.p_BP_B, &legs);
  LegVector lengths;
  for (int i = 0; i < kLegCount; ++i) lengths[i] = legs.d[static_cast<size_t>(i)].norm();
  Matrix6d J;
  FillJacobian(legs, lengths, &J);
  return J;
}

bool IsSingular(const StewartGeometry& g, const Pose& pose) {
  const Eigen::PartialPivLU<Matrix6d> lu(LegJacobian(g, pose));
  const double ratio = PivotRatio(lu);
  return !(ratio > kSingularPivotRatio);
}

Status CheckWorkspace(const StewartGeometry& g, const Pose& pose) {
  const LegVector legs = InverseKinematics(g, pose);
  for (int i = 0; i < kLegCount; ++i) {
    if (!(legs[i] >= g.leg_min_m && legs[i] <= g.leg_max_m)) {
      return OutOfRange("leg " + std::to_string(i + 1) + " would be " + FormatNumber(legs[i]) +
                        " m, outside its stroke [" + FormatNumber(g.leg_min_m) + ", " + FormatNumber(g.leg_max_m) +
                        "] m");
    }
  }
  return Status::Ok();
}

std::string_view FkStatusName(FkStatus status) {
  switch (status) {
    case FkStatus::kConverged: return "converged";
    case FkStatus::kIterationLimit: return "iteration_limit";
    case FkStatus::kDiverged: return "diverged";
    case FkStatus::kSingular: return "singular";
  }
  return "unknown";
}

FkResult ForwardKinematics(const StewartGeometry& g, const LegVector& legs_m,
                           const Pose& initial_guess, const FkOptions& options) {
  FkResult result;
  Eigen::Vector3d p = initial_guess.p_BP_B;
  Eigen::Quaterniond q = initial_guess.q_BP.normalized();
  // Any pose a real platform can take keeps its legs within a few leg lengths of the base.
  const double divergence_bound_m = 10.0 * legs_m.cwiseAbs().maxCoeff() + 1.0;

  LegVectors legs;
  LegVector lengths;
  Matrix6d J;
  for (int iteration = 0;; ++iteration) {
    ComputeLegVectors(g, q.toRotationMatrix(), p, &legs);
    for (int i = 0; i < kLegCount; ++i) lengths[i] = legs.d[static_cast<size_t>(i)].norm();
    const LegVector f = lengths - legs_m;
    result.residual_m = f.cwiseAbs().maxCoeff();
    result.iterations = iteration;
    if (!std::isfinite(result.residual_m) || result.residual_m > divergence_bound_m ||
        !p.allFinite()) {
      result.status = FkStatus::kDiverged;
      return result;
    }
    if (result.residual_m <= options.tolerance_m) {
      result.status = FkStatus::kConverged;
      result.pose.p_BP_B = p;
      result.pose.q_BP = q;
      return result;
    }
    if (iteration >= options.max_iterations) {
      result.status = FkStatus::kIterationLimit;
      return result;
    }
    FillJacobian(legs, lengths, &J);
    const Eigen::PartialPivLU<Matrix6d> lu(J);
    if (!(PivotRatio(lu) > kSingularPivotRatio)) {
      result.status = FkStatus::kSingular;
      return result;
    }
    const Vector6d step = lu.solve(-f);
    p += step.head<3>();
    q = (QuaternionExp(step.tail<3>()) * q).normalized();
  }
}

Status FkFailureStatus(const FkResult& r) {
  if (r.ok()) return Status::Ok();
  return OutOfRange("no pose satisfies these leg lengths: forward kinematics " +
                    std::string(FkStatusName(r.status)) + " after " +
                    std::to_string(r.iterations) + " iterations (leg residual " +
                    FormatNumber(r.residual_m) + " m)");
}

}  // namespace conelab
