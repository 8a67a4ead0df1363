#include "core/math/rotation.h"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "core/math/units.h"

namespace conelab {
namespace {

TEST(EulerZyx, RoundTripOverSeededSweep) {
  // GIVEN random angles away from gimbal lock
  std::mt19937_64 rng(20231);
  std::uniform_real_distribution<double> angle(-3.0, 3.0), pitch(-1.5, 1.5);
  for (int k = 0; k < 2000; ++k) {
    const EulerZyx e{angle(rng), pitch(rng), angle(rng)};
    // WHEN converted to a rotation and back
    const EulerZyx back = EulerZyxFromRotation(RotationFromEulerZyx(e));
    // THEN the angles return
    EXPECT_NEAR(back.roll_rad, e.roll_rad, 1e-12);
    EXPECT_NEAR(back.pitch_rad, e.pitch_rad, 1e-12);
    EXPECT_NEAR(back.yaw_rad, e.yaw_rad, 1e-12);
    // AND the quaternion form is the same rotation
    EXPECT_TRUE(QuaternionFromEulerZyx(e).toRotationMatrix().isApprox(RotationFromEulerZyx(e),
                                                                      1e-14));
  }
}

TEST(EulerZyx, MatchesTheStatedFormulas) {
  // R = Rz(yaw) Ry(pitch) Rx(roll): roll = atan2(R32, R33), pitch = -asin(R31).
  const Eigen::Matrix3d R = RotationFromEulerZyx({0.1, -0.2, 0.3});
  EXPECT_NEAR(std::atan2(R(2, 1), R(2, 2)), 0.1, 1e-15);
  EXPECT_NEAR(-std::asin(R(2, 0)), -0.2, 1e-15);
  // A pure roll rotates y towards z (active, right-handed).
  const Eigen::Vector3d y_rotated = RotationFromEulerZyx({kPi / 2, 0, 0}) * Eigen::Vector3d::UnitY();
  EXPECT_TRUE(y_rotated.isApprox(Eigen::Vector3d::UnitZ(), 1e-15));
}

TEST(EulerZyx, GimbalLockGivesNoNan) {
  Eigen::Matrix3d R = RotationY(kPi / 2);
  R(2, 0) = -1.0 - 1e-15;  // rounding just past the boundary
  const EulerZyx e = EulerZyxFromRotation(R);
  EXPECT_TRUE(std::isfinite(e.pitch_rad));
  EXPECT_NEAR(e.pitch_rad, kPi / 2, 1e-7);
}

TEST(QuaternionExp, MatchesAngleAxisIncludingTinyAngles) {
  for (const double angle : {0.0, 1e-12, 1e-6, 1e-4, 0.3, 2.5}) {
    const Eigen::Vector3d axis = Eigen::Vector3d(1, -2, 0.5).normalized();
    const Eigen::Quaterniond q = QuaternionExp(angle * axis);
    const Eigen::Quaterniond expected(Eigen::AngleAxisd(angle, axis));
    EXPECT_NEAR(q.w(), expected.w(), 1e-16);
    EXPECT_TRUE(q.vec().isApprox(expected.vec(), 1e-15) || angle == 0.0);
    EXPECT_NEAR(q.norm(), 1.0, 1e-15);
  }
}

TEST(QuaternionLog, InvertsQuaternionExp) {
  for (const double angle : {0.0, 1e-10, 1e-3, 0.7, 3.0}) {
    const Eigen::Vector3d v = angle * Eigen::Vector3d(0.3, -0.9, 0.2).normalized();
    EXPECT_LT((QuaternionLog(QuaternionExp(v)) - v).norm(), 1e-15);
    EXPECT_LT((QuaternionLog(Eigen::Quaterniond(-QuaternionExp(v).coeffs())) - v).norm(), 1e-15);
  }
}

TEST(TiltAngle, IsTheAngleOfTheZAxis) {
  for (const double a : {1e-9, 0.01, 0.5, 1.2}) {
    EXPECT_NEAR(TiltAngle(Eigen::Quaterniond(Eigen::AngleAxisd(a, Eigen::Vector3d::UnitX()))), a,
                1e-15);
    // Yaw does not tilt.
    const Eigen::Quaterniond q = Eigen::Quaterniond(Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitZ())) *
                                 Eigen::Quaterniond(Eigen::AngleAxisd(a, Eigen::Vector3d::UnitY()));
    EXPECT_NEAR(TiltAngle(q), a, 1e-14);
  }
}

TEST(Units, DegreesAndRadians) {
  EXPECT_DOUBLE_EQ(DegToRad(180.0), kPi);
  EXPECT_DOUBLE_EQ(RadToDeg(kPi / 4), 45.0);
  EXPECT_DOUBLE_EQ(AngularFrequency(1.0), 2.0 * kPi);
}

}  // namespace
}  // namespace conelab
