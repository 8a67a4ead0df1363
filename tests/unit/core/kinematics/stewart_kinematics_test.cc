#include "core/kinematics/stewart_kinematics.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "core/math/rotation.h"
#include "core/math/units.h"
#include "core/motion/motion.h"
#include "core/motion/pivot.h"

namespace conelab {
namespace {

double AngleBetween(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
  return a.angularDistance(b);
}

// Random poses that keep every leg inside the stroke (rejection sampling).
std::vector<Pose> WorkspaceSweep(const StewartGeometry& g, int count, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> xy(-0.08, 0.08), z(-0.08, 0.08), tilt(-0.3, 0.3),
      yaw(-0.4, 0.4);
  std::vector<Pose> poses;
  while (static_cast<int>(poses.size()) < count) {
    Pose pose;
    pose.p_BP_B = Eigen::Vector3d(xy(rng), xy(rng), g.home_height_m + z(rng));
    pose.q_BP = QuaternionFromEulerZyx({tilt(rng), tilt(rng), yaw(rng)});
    if (CheckWorkspace(g, pose).ok()) poses.push_back(pose);
  }
  return poses;
}

TEST(InverseKinematics, HomeLegsMatchTheGeometry) {
  const StewartGeometry g = DefaultGeometry();
  const LegVector legs = InverseKinematics(g, g.HomePose());
  for (int i = 0; i < kLegCount; ++i) {
    const size_t k = static_cast<size_t>(i);
    const Eigen::Vector3d horizontal = g.p_PB_P[k] - g.p_BA_B[k];
    EXPECT_NEAR(legs[i], std::hypot(horizontal.norm(), g.home_height_m), 1e-15);
  }
  // The symmetric layout gives six equal legs at home.
  EXPECT_NEAR(legs.maxCoeff() - legs.minCoeff(), 0.0, 1e-15);
}

TEST(InverseKinematics, PureVerticalLiftIsPythagoras) {
  const StewartGeometry g = DefaultGeometry();
  Pose pose = g.HomePose();
  pose.p_BP_B.z() += 0.05;
  const LegVector legs = InverseKinematics(g, pose);
  const double horizontal = (g.p_PB_P[0] - g.p_BA_B[0]).norm();
  EXPECT_NEAR(legs[0], std::hypot(horizontal, g.home_height_m + 0.05), 1e-15);
}

TEST(ForwardKinematics, RoundTripsInverseKinematicsAcrossTheWorkspaceFromHome) {
  // GIVEN a seeded sweep of reachable poses
  const StewartGeometry g = DefaultGeometry();
  int worst_iterations = 0;
  for (const Pose& pose : WorkspaceSweep(g, 3000, 42)) {
    // WHEN forward kinematics solves the legs inverse kinematics gives, starting cold from home
    const FkResult fk = ForwardKinematics(g, InverseKinematics(g, pose), g.HomePose());
    // THEN it converges to the same pose
    ASSERT_TRUE(fk.ok()) << FkStatusName(fk.status);
    EXPECT_LT((fk.pose.p_BP_B - pose.p_BP_B).norm(), 1e-9);
    EXPECT_LT(AngleBetween(fk.pose.q_BP, pose.q_BP), 1e-9);
    EXPECT_LE(fk.residual_m, 1e-11);
    worst_iterations = std::max(worst_iterations, fk.iterations);
  }
  // AND within a bounded number of Newton steps
  EXPECT_LE(worst_iterations, 8);
}

TEST(ForwardKinematics, WarmStartAlongAConeConvergesInFewSteps) {
  const StewartGeometry g = DefaultGeometry();
  const MotionSpec cone = ClassicalCone{DegToRad(10.0), 1.0};
  auto pose_at = [&](double t) {
    return PoseAboutPivot(EvaluateMotion(cone, t), g.HomePose().p_BP_B, Eigen::Vector3d(0, 0, 0.1))
        .pose;
  };
  Pose previous = pose_at(0.0);
  for (int k = 1; k < 2000; ++k) {
    const Pose pose = pose_at(k * 1e-3);  // 1 kHz servo cycle
    const FkResult fk = ForwardKinematics(g, InverseKinematics(g, pose), previous);
    ASSERT_TRUE(fk.ok());
    EXPECT_LE(fk.iterations, 3);
    EXPECT_LT((fk.pose.p_BP_B - pose.p_BP_B).norm(), 1e-9);
    EXPECT_LT(AngleBetween(fk.pose.q_BP, pose.q_BP), 1e-9);
    previous = fk.pose;
  }
}

TEST(ForwardKinematics, ReportsTypedFailuresInsteadOfAWrongAnswer) {
  const StewartGeometry g = DefaultGeometry();
  // Legs far too short to span base and platform joints: no pose exists.
  LegVector impossible = LegVector::Constant(0.05);
  const FkResult none = ForwardKinematics(g, impossible, g.HomePose());
  EXPECT_FALSE(none.ok());
  EXPECT_NE(none.status, FkStatus::kConverged);
  EXPECT_NE(FkFailureStatus(none).message().find("forward kinematics"), std::string::npos);

  // An iteration cap too small for a cold start.
  const Pose far = WorkspaceSweep(g, 1, 3)[0];
  FkOptions one_step;
  one_step.max_iterations = 1;
  const FkResult capped = ForwardKinematics(g, InverseKinematics(g, far), g.HomePose(), one_step);
  EXPECT_EQ(capped.status, FkStatus::kIterationLimit);
  EXPECT_EQ(capped.iterations, 1);

  // A guess with the platform in the base plane: every leg horizontal, J has no z column.
  Pose flat;
  flat.p_BP_B = Eigen::Vector3d::Zero();
  const FkResult singular = ForwardKinematics(g, InverseKinematics(g, g.HomePose()), flat);
  EXPECT_EQ(singular.status, FkStatus::kSingular);
}

TEST(LegJacobian, MatchesFiniteDifferencesOverAnOrientationSweep) {
  const StewartGeometry g = DefaultGeometry();
  for (const Pose& pose : WorkspaceSweep(g, 200, 11)) {
    const Matrix6d J = LegJacobian(g, pose);
    const double h = 1e-7;
    for (int j = 0; j < 6; ++j) {
      Pose plus = pose, minus = pose;
      if (j < 3) {
        plus.p_BP_B[j] += h;
        minus.p_BP_B[j] -= h;
      } else {
        Eigen::Vector3d d = Eigen::Vector3d::Zero();
        d[j - 3] = h;
        plus.q_BP = QuaternionExp(d) * pose.q_BP;
        minus.q_BP = QuaternionExp(-d) * pose.q_BP;
      }
      const LegVector numeric = (InverseKinematics(g, plus) - InverseKinematics(g, minus)) / (2 * h);
      EXPECT_LT((J.col(j) - numeric).cwiseAbs().maxCoeff(), 1e-8) << "column " << j;
    }
  }
}

TEST(LegMotionOf, SpeedsAndAccelerationsAreTheDerivativesOfTheLengths) {
  const StewartGeometry g = DefaultGeometry();
  const MotionSpec cone = ClassicalCone{DegToRad(8.0), 2.0};
  const Eigen::Vector3d home = g.HomePose().p_BP_B, pivot(0.02, 0, 0.1);
  auto sample = [&](double t) { return PoseAboutPivot(EvaluateMotion(cone, t), home, pivot); };
  for (double t = 0.0; t < 0.5; t += 0.0123) {
    const double h = 1e-5;
    const LegMotion m = LegMotionOf(g, sample(t));
    const LegVector lp = InverseKinematics(g, sample(t + h).pose);
    const LegVector lm = InverseKinematics(g, sample(t - h).pose);
    EXPECT_LT((m.length_m - InverseKinematics(g, sample(t).pose)).cwiseAbs().maxCoeff(), 1e-15);
    EXPECT_LT((m.speed_m_s - (lp - lm) / (2 * h)).cwiseAbs().maxCoeff(), 1e-8);
    EXPECT_LT((m.acceleration_m_s2 - (lp - 2 * m.length_m + lm) / (h * h)).cwiseAbs().maxCoeff(),
              1e-3);
  }
}

TEST(CheckWorkspace, NamesTheLegAndTheStroke) {
  const StewartGeometry g = DefaultGeometry();
  EXPECT_TRUE(CheckWorkspace(g, g.HomePose()).ok());
  Pose high = g.HomePose();
  high.p_BP_B.z() = 0.9;
  const Status s = CheckWorkspace(g, high);
  EXPECT_EQ(s.code(), StatusCode::kOutOfRange);
  EXPECT_NE(s.message().find("leg 1"), std::string::npos);
  EXPECT_NE(s.message().find("[0.55, 0.79] m"), std::string::npos);
}

TEST(ValidateGeometry, AcceptsTheDefaultAndNamesBadFields) {
  EXPECT_TRUE(ValidateGeometry(DefaultGeometry()).ok());
  StewartGeometry g = DefaultGeometry();
  g.leg_max_m = 0.5;
  EXPECT_NE(ValidateGeometry(g).message().find("leg_max_m"), std::string::npos);
  g = DefaultGeometry();
  g.home_height_m = 1.5;
  EXPECT_NE(ValidateGeometry(g).message().find("outside the stroke"), std::string::npos);
  g = DefaultGeometry();
  g.leg_speed_max_m_s = std::nan("");
  EXPECT_NE(ValidateGeometry(g).message().find("leg_speed_max_m_s"), std::string::npos);
  g = DefaultGeometry();
  for (auto& b : g.p_PB_P) b = Eigen::Vector3d::Zero();  // all legs meet in one point
  EXPECT_NE(ValidateGeometry(g).message().find("singular"), std::string::npos);
}

}  // namespace
}  // namespace conelab
