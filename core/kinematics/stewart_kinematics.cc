#include "core/kinematics/stewart_kinematics.h"
#include "core/common/format.h"

#include <cmath>
#include <string>

#include <algorithm>
#include <limits>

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

// Solves J x = b by Gaussian elimination with partial pivoting, fully unrolled for 6x6 (Eigen's
// generic LU is several times slower at this size). Returns the ratio of the smallest to the
// largest pivot magnitude: a cheap rank test.
inline double Solve6(const Matrix6d& J_in, Vector6d b, Vector6d* x) {
  Eigen::Matrix<double, 6, 6, Eigen::RowMajor> J = J_in;  // row swaps are contiguous
  double min_pivot = std::numeric_limits<double>::infinity(), max_pivot = 0.0;
  for (int c = 0; c < 6; ++c) {
    int p = c;
    for (int r = c + 1; r < 6; ++r) {
      if (std::fabs(J(r, c)) > std::fabs(J(p, c))) p = r;
    }
    if (p != c) {
      J.row(p).swap(J.row(c));
      std::swap(b[p], b[c]);
    }
    const double pivot = J(c, c);
    min_pivot = std::min(min_pivot, std::fabs(pivot));
    max_pivot = std::max(max_pivot, std::fabs(pivot));
    if (pivot == 0.0) return 0.0;
    for (int r = c + 1; r < 6; ++r) {
      const double f = J(r, c) / pivot;
      for (int k = c + 1; k < 6; ++k) J(r, k) -= f * J(c, k);
      b[r] -= f * b[c];
    }
  }
  for (int r = 5; r >= 0; --r) {
    double sum = b[r];
    for (int k = r + 1; k < 6; ++k) sum -= J(r, k) * (*x)[k];
    (*x)[r] = sum / J(r, r);
  }
  return max_pivot > 0.0 ? min_pivot / max_pivot : 0.0;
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
  Vector6d x;
  const double ratio = Solve6(LegJacobian(g, pose), Vector6d::Zero(), &x);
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
    Vector6d step;
    if (!(Solve6(J, -f, &step) > kSingularPivotRatio)) {
      result.status = FkStatus::kSingular;
      return result;
    }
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
