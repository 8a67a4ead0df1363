#include "rig/twin/simulated_rig.h"

#include <cmath>

#include <gtest/gtest.h>

#include "core/kinematics/stewart_kinematics.h"
#include "core/math/units.h"
#include "core/motion/motion.h"
#include "core/motion/pivot.h"

namespace conelab::rig {
namespace {

TEST(SensorTruthTracker, SpecificForceAndRateMatchTheAnalyticMotion) {
  // GIVEN a classical cone about a pivot, with the sensor mounted 5 cm off the pivot
  const MotionSpec cone = ClassicalCone{DegToRad(6.0), 2.0};
  const Eigen::Vector3d home(0, 0, 0.6), pivot(0, 0, 0.1), p_PS(0.03, 0.0, 0.14);
  const double dt = 1e-3;
  auto pose_at = [&](double t) { return PoseAboutPivot(EvaluateMotion(cone, t), home, pivot); };
  SensorTruthTracker tracker(p_PS, Eigen::Quaterniond::Identity(), dt, pose_at(-dt).pose, -dt);
  tracker.Push(0.0, pose_at(0.0).pose);
  for (int k = 1; k < 1000; ++k) {
    // WHEN the poses are pushed one servo cycle at a time
    const SensorTruth truth = tracker.Push(k * dt, pose_at(k * dt).pose);
    // THEN the truth is that of the previous cycle: exact kinematics of the mounting point
    const PoseSample s = pose_at(truth.t_s);
    const Eigen::Vector3d r = s.pose.q_BP * p_PS;
    const Eigen::Vector3d a = s.a_BP_B + s.wdot_BP_B.cross(r) + s.w_BP_B.cross(s.w_BP_B.cross(r));
    const Eigen::Vector3d f_S =
        s.pose.q_BP.conjugate() * (a + Eigen::Vector3d(0, 0, kStandardGravity_m_s2));
    const Eigen::Vector3d w_S = s.pose.q_BP.conjugate() * s.w_BP_B;
    EXPECT_NEAR(truth.t_s, (k - 1) * dt, 1e-15);
    EXPECT_LT((truth.specific_force_S - f_S).norm(), 2e-4);  // O(dt^2) of a ~5 m/s^2 signal
    // Central differences over +-dt of a rate vector turning at w: relative error ~ (w dt)^2 / 2.
    const double w = kTwoPi * 2.0 * 1e-3;
    EXPECT_LT((truth.rate_S - w_S).norm(), w_S.norm() * w * w);
  }
}

StewartTwinConfig Config(const std::string& device, uint64_t seed) {
  StewartTwinConfig c;
  c.device = *ParseDeviceProfile(device);
  c.seed = seed;
  c.device_warmup_s = 1.0;
  return c;
}

TEST(SimulatedStewartRig, FollowsTheLifecycle) {
  SimulatedStewartRig rig(Config("ideal", 1));
  const LegVector home = InverseKinematics(rig.platform().geometry(),
                                           rig.platform().geometry().HomePose());
  EXPECT_EQ(rig.platform().Command(home, LegVector::Zero()).code(),
            StatusCode::kFailedPrecondition);
  ASSERT_TRUE(rig.platform().BringUp().ok());
  EXPECT_TRUE(rig.platform().Command(home, LegVector::Zero()).ok());
  LegVector legs;
  double t = 0;
  ASSERT_TRUE(rig.platform().ReadLegs(&legs, &t).ok());
  EXPECT_DOUBLE_EQ(t, 1e-3);
  EXPECT_LT((legs - home).cwiseAbs().maxCoeff(), 1e-6);
  EXPECT_EQ(rig.platform().Command(home * std::nan(""), LegVector::Zero()).code(),
            StatusCode::kInvalidArgument);
  EXPECT_TRUE(rig.platform().Deactivate().ok());
  EXPECT_EQ(rig.platform().Command(home, LegVector::Zero()).code(),
            StatusCode::kFailedPrecondition);
}

TEST(SimulatedStewartRig, SameSeedSameBitsOtherSeedOtherNoise) {
  auto run = [](uint64_t seed) {
    SimulatedStewartRig rig(Config("bw-vg500", seed));
    EXPECT_TRUE(rig.platform().BringUp().ok());
    EXPECT_TRUE(rig.inclinometer().BringUp().ok());
    const StewartGeometry& g = rig.platform().geometry();
    std::vector<double> out;
    for (int k = 0; k < 500; ++k) {
      Pose p = g.HomePose();
      p.q_BP = QuaternionFromEulerZyx({0.02 * std::sin(k * 0.01), 0.0, 0.0});
      EXPECT_TRUE(rig.platform().Command(InverseKinematics(g, p), LegVector::Zero()).ok());
      LegVector legs;
      double t;
      EXPECT_TRUE(rig.platform().ReadLegs(&legs, &t).ok());
      out.push_back(legs[0]);
      std::vector<TiltReading> readings;
      EXPECT_TRUE(rig.inclinometer().Read(&readings).ok());
      for (const TiltReading& r : readings) out.push_back(r.roll_rad);
    }
    return out;
  };
  EXPECT_EQ(run(5), run(5));
  EXPECT_NE(run(5), run(6));
}

}  // namespace
}  // namespace conelab::rig
