#include "core/motion/pivot.h"

#include <gtest/gtest.h>

#include "core/math/units.h"

namespace conelab {
namespace {

TEST(PoseAboutPivot, ThePivotStaysFixedAndDerivativesAreExact) {
  // GIVEN a cone about a pivot 0.12 m above (and off-centre of) the top plate
  const MotionSpec cone = ClassicalCone{DegToRad(10.0), 1.3};
  const Eigen::Vector3d p_home(0, 0, 0.6), p_PC_P(0.01, -0.02, 0.12);
  for (double t = 0.0; t < 2.0; t += 0.0377) {
    // WHEN the platform pose is formed
    const PoseSample s = PoseAboutPivot(EvaluateMotion(cone, t), p_home, p_PC_P);
    // THEN the pivot's base position never moves
    const Eigen::Vector3d pivot_B = s.pose.p_BP_B + s.pose.q_BP * p_PC_P;
    EXPECT_LT((pivot_B - (p_home + p_PC_P)).norm(), 1e-15);
    // AND velocity and acceleration are the derivatives of the position
    const double h = 1e-5;
    const Eigen::Vector3d pp = PoseAboutPivot(EvaluateMotion(cone, t + h), p_home, p_PC_P).pose.p_BP_B;
    const Eigen::Vector3d pm = PoseAboutPivot(EvaluateMotion(cone, t - h), p_home, p_PC_P).pose.p_BP_B;
    EXPECT_LT((s.v_BP_B - (pp - pm) / (2 * h)).norm(), 1e-9);
    EXPECT_LT((s.a_BP_B - (pp - 2 * s.pose.p_BP_B + pm) / (h * h)).norm(), 1e-4);
  }
}

TEST(PoseAboutPivot, PivotAtTheOriginIsPureRotation) {
  const PoseSample s = PoseAboutPivot(EvaluateMotion(ClassicalCone{0.2, 1.0}, 0.3),
                                      Eigen::Vector3d(0, 0, 0.6), Eigen::Vector3d::Zero());
  EXPECT_LT((s.pose.p_BP_B - Eigen::Vector3d(0, 0, 0.6)).norm(), 1e-16);
  EXPECT_LT(s.v_BP_B.norm(), 1e-16);
}

}  // namespace
}  // namespace conelab
