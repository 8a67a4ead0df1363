#include "core/motion/motion.h"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "core/math/units.h"

namespace conelab {
namespace {

double QuaternionDistance(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
  return std::min((a.coeffs() - b.coeffs()).norm(), (a.coeffs() + b.coeffs()).norm());
}

std::vector<MotionSpec> SampleMotions() {
  return {
      ClassicalCone{DegToRad(10.0), 0.7},
      AttitudeCone{ClassicalCone{DegToRad(5.0), 2.0}, EulerZyx{DegToRad(1.0), DegToRad(-0.5), DegToRad(0.3)}},
      DualFrequencyCone{DegToRad(8.0), 1.3, 0.5},
      TurntableSwing{SwingAxis::kPitch, DegToRad(12.0), 1.7},
  };
}

TEST(ClassicalCone, MatchesThePaperQuaternionAndTiltsByExactlyTheConeAngle) {
  // GIVEN a seeded sweep of cone angles, frequencies and times
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> angle(0.0, DegToRad(45.0)), freq(0.01, 20.0),
      time(0.0, 1000.0);
  for (int k = 0; k < 1000; ++k) {
    const double a = angle(rng), f = freq(rng), t = time(rng);
    // WHEN the classical cone is evaluated
    const RotationSample s = EvaluateMotion(ClassicalCone{a, f}, t);
    // THEN q = [cos(a/2), sin(a/2) cos wt, sin(a/2) sin wt, 0] and the body z axis tilts by a
    const double w = kTwoPi * f;
    const Eigen::Quaterniond expected(std::cos(a / 2), std::sin(a / 2) * std::cos(w * t),
                                      std::sin(a / 2) * std::sin(w * t), 0.0);
    EXPECT_LT(QuaternionDistance(s.q_WB, expected), 1e-15);
    EXPECT_NEAR(TiltAngle(s.q_WB), a, 1e-12);
  }
}

TEST(ClassicalCone, AngularVelocityMatchesClosedForm) {
  // 2 qdot q* = w (-sin a sin wt, sin a cos wt, 1 - cos a) for the classical cone.
  const double a = DegToRad(10.0), f = 1.5, w = kTwoPi * f;
  for (double t = 0.0; t < 2.0; t += 0.037) {
    const RotationSample s = EvaluateMotion(ClassicalCone{a, f}, t);
    const Eigen::Vector3d expected(-std::sin(a) * std::sin(w * t), std::sin(a) * std::cos(w * t),
                                   1.0 - std::cos(a));
    EXPECT_TRUE(s.w_WB_W.isApprox(w * expected, 1e-13));
    // Its derivative: w^2 (-sin a cos wt, -sin a sin wt, 0).
    const Eigen::Vector3d expected_acc(-std::sin(a) * std::cos(w * t),
                                       -std::sin(a) * std::sin(w * t), 0.0);
    EXPECT_LT((s.wdot_WB_W - w * w * expected_acc).norm(), 1e-12 * w * w);
  }
}

TEST(ClassicalCone, AReversedConeTurnsTheOtherWayAndItsConingRateReverses) {
  // The reversed cone is the cone at -w: q = [cos(a/2), sin(a/2) cos wt, -sin(a/2) sin wt, 0],
  // and its rate 2 qdot q* = w (-sin a sin wt, -sin a cos wt, -(1 - cos a)): the coning rate
  // about the vertical changes sign, the tilt does not.
  const double a = DegToRad(10.0), f = 1.5, w = kTwoPi * f;
  for (double t = 0.0; t < 2.0; t += 0.037) {
    const RotationSample s = EvaluateMotion(ClassicalCone{a, f, true}, t);
    const Eigen::Quaterniond expected(std::cos(a / 2), std::sin(a / 2) * std::cos(w * t),
                                      -std::sin(a / 2) * std::sin(w * t), 0.0);
    EXPECT_LT(QuaternionDistance(s.q_WB, expected), 1e-15);
    const Eigen::Vector3d rate(-std::sin(a) * std::sin(w * t), -std::sin(a) * std::cos(w * t),
                               -(1.0 - std::cos(a)));
    EXPECT_TRUE(s.w_WB_W.isApprox(w * rate, 1e-13));
    EXPECT_NEAR(TiltAngle(s.q_WB), a, 1e-12);
  }
  // A reversed dual cone flips its Y component.
  const RotationSample d = EvaluateMotion(DualFrequencyCone{DegToRad(8.0), 1.3, 0.5, true}, 0.3);
  const RotationSample e = EvaluateMotion(DualFrequencyCone{DegToRad(8.0), 1.3, 0.5}, 0.3);
  EXPECT_DOUBLE_EQ(d.q_WB.y(), -e.q_WB.y());
  EXPECT_DOUBLE_EQ(d.q_WB.x(), e.q_WB.x());
  EXPECT_TRUE(MotionReversed(AttitudeCone{ClassicalCone{a, f, true}, EulerZyx{}}));
}

TEST(ClassicalCone, RollAndPitchOscillateWithTheConeAngleNinetyDegreesApart) {
  const double a = DegToRad(2.0), f = 1.0;
  double max_roll = 0, max_pitch = 0, roll_at_zero_pitch = 0;
  for (int k = 0; k < 4000; ++k) {
    const double t = k / 4000.0;
    const EulerZyx e = EulerZyxFromQuaternion(EvaluateMotion(ClassicalCone{a, f}, t).q_WB);
    max_roll = std::max(max_roll, std::fabs(e.roll_rad));
    max_pitch = std::max(max_pitch, std::fabs(e.pitch_rad));
    if (k == 0) roll_at_zero_pitch = e.roll_rad;
  }
  EXPECT_NEAR(max_roll, a, 1e-4);
  EXPECT_NEAR(max_pitch, a, 1e-4);
  // At t = 0 the rotation axis is x: pure roll, zero pitch (pitch peaks a quarter period later).
  EXPECT_NEAR(roll_at_zero_pitch, a, 1e-12);
}

TEST(DualFrequencyCone, EqualsClassicalWhenFrequenciesAreEqual) {
  for (double t = 0.0; t < 5.0; t += 0.0173) {
    const RotationSample dual = EvaluateMotion(DualFrequencyCone{0.2, 0.9, 0.9}, t);
    const RotationSample classical = EvaluateMotion(ClassicalCone{0.2, 0.9}, t);
    EXPECT_LT(QuaternionDistance(dual.q_WB, classical.q_WB), 1e-15);
    EXPECT_TRUE(dual.w_WB_W.isApprox(classical.w_WB_W, 1e-12));
    EXPECT_LT((dual.wdot_WB_W - classical.wdot_WB_W).norm(), 1e-11);
  }
}

TEST(DualFrequencyCone, MatchesThePaperQuaternion) {
  const double a = 0.15, f1 = 2.0, f2 = 0.5, s = std::sin(a / 2);
  for (double t = 0.0; t < 4.0; t += 0.031) {
    const double x = s * std::cos(kTwoPi * f1 * t), y = s * std::sin(kTwoPi * f2 * t);
    const Eigen::Quaterniond expected(std::sqrt(1 - x * x - y * y), x, y, 0);
    EXPECT_LT(QuaternionDistance(EvaluateMotion(DualFrequencyCone{a, f1, f2}, t).q_WB, expected),
              1e-15);
  }
}

TEST(AttitudeCone, ZeroDeflectionEqualsClassicalAndDeflectionIsARightFactor) {
  const ClassicalCone cone{DegToRad(10.0), 1.0};
  const EulerZyx deflection{DegToRad(1.0), DegToRad(0.2), DegToRad(-0.4)};
  const Eigen::Matrix3d R_PS = RotationZ(deflection.yaw_rad) * RotationY(deflection.pitch_rad) *
                               RotationX(deflection.roll_rad);
  for (double t = 0.0; t < 3.0; t += 0.05) {
    const RotationSample classical = EvaluateMotion(cone, t);
    const RotationSample zero = EvaluateMotion(AttitudeCone{cone, EulerZyx{}}, t);
    EXPECT_LT(QuaternionDistance(zero.q_WB, classical.q_WB), 1e-15);
    const RotationSample deflected = EvaluateMotion(AttitudeCone{cone, deflection}, t);
    EXPECT_TRUE(deflected.q_WB.toRotationMatrix().isApprox(
        classical.q_WB.toRotationMatrix() * R_PS, 1e-14));
    // The mount is rigid: the sensor rotates with the platform's angular velocity.
    EXPECT_TRUE(deflected.w_WB_W.isApprox(classical.w_WB_W, 1e-12));
  }
}

TEST(TurntableSwing, IsASineAboutItsAxis) {
  const double A = DegToRad(5.0), f = 0.8;
  for (double t = 0.0; t < 2.0; t += 0.01) {
    const double angle = A * std::sin(kTwoPi * f * t);
    const EulerZyx roll = EulerZyxFromQuaternion(EvaluateMotion(TurntableSwing{SwingAxis::kRoll, A, f}, t).q_WB);
    EXPECT_NEAR(roll.roll_rad, angle, 1e-15);
    EXPECT_NEAR(roll.pitch_rad, 0.0, 1e-15);
    const EulerZyx pitch = EulerZyxFromQuaternion(EvaluateMotion(TurntableSwing{SwingAxis::kPitch, A, f}, t).q_WB);
    EXPECT_NEAR(pitch.pitch_rad, angle, 1e-15);
    EXPECT_NEAR(pitch.roll_rad, 0.0, 1e-15);
  }
}

// Central differences of the orientation: w_W = vec(2 qdot q*).
Eigen::Vector3d NumericAngularVelocity(const MotionSpec& m, double t, double h) {
  const Eigen::Quaterniond q0 = EvaluateMotion(m, t).q_WB;
  Eigen::Quaterniond qp = EvaluateMotion(m, t + h).q_WB, qm = EvaluateMotion(m, t - h).q_WB;
  if (qp.dot(q0) < 0) qp.coeffs() *= -1;
  if (qm.dot(q0) < 0) qm.coeffs() *= -1;
  Eigen::Quaterniond qdot;
  qdot.coeffs() = (qp.coeffs() - qm.coeffs()) / (2 * h);
  return 2.0 * (qdot * q0.conjugate()).vec();
}

TEST(Motions, DerivativesMatchFiniteDifferences) {
  for (const MotionSpec& m : SampleMotions()) {
    for (double t = 0.013; t < 3.0; t += 0.097) {
      const RotationSample s = EvaluateMotion(m, t);
      const double h = 1e-5;
      EXPECT_LT((s.w_WB_W - NumericAngularVelocity(m, t, h)).norm(), 1e-7);
      const Eigen::Vector3d wdot =
          (EvaluateMotion(m, t + h).w_WB_W - EvaluateMotion(m, t - h).w_WB_W) / (2 * h);
      EXPECT_LT((s.wdot_WB_W - wdot).norm(), 1e-5 * std::max(1.0, wdot.norm()));
    }
  }
}

TEST(Motions, QuaternionsStayUnitOverLongTimes) {
  for (const MotionSpec& m : SampleMotions()) {
    for (double t = 0.0; t < 1e6; t += 9973.1) {
      EXPECT_NEAR(EvaluateMotion(m, t).q_WB.norm(), 1.0, 1e-15);
    }
  }
}

TEST(Motions, ValidationNamesTheParameterAndRange) {
  const Status nan_freq = ValidateMotion(ClassicalCone{0.1, std::nan("")});
  EXPECT_EQ(nan_freq.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(nan_freq.message().find("frequency_hz"), std::string::npos);
  EXPECT_NE(nan_freq.message().find("(0, 100]"), std::string::npos);
  EXPECT_FALSE(ValidateMotion(ClassicalCone{0.1, -1.0}).ok());
  EXPECT_FALSE(ValidateMotion(ClassicalCone{-0.1, 1.0}).ok());
  EXPECT_FALSE(ValidateMotion(ClassicalCone{1.0, 1.0}).ok());  // > 45 deg
  EXPECT_FALSE(ValidateMotion(DualFrequencyCone{0.1, 1.0, 0.0}).ok());
  const Status deflection =
      ValidateMotion(AttitudeCone{ClassicalCone{0.1, 1.0}, EulerZyx{0.5, 0, 0}});
  EXPECT_NE(deflection.message().find("deflection.phi_rad"), std::string::npos);
  for (const MotionSpec& m : SampleMotions()) EXPECT_TRUE(ValidateMotion(m).ok());
}

TEST(MotionProgram, StartsAndEndsAtHomeAtRestAndMatchesTheModelWhileHolding) {
  for (const MotionSpec& m : SampleMotions()) {
    const MotionProgram program(m, RampTiming{2.0, 3.0, 2.0});
    const Eigen::Quaterniond mount = MountRotation(m);
    for (const double t : {-1.0, 0.0, 7.0, 8.0}) {
      const RotationSample s = program.Evaluate(t);
      EXPECT_LT(QuaternionDistance(s.q_WB, mount), 1e-15);
      EXPECT_LT(s.w_WB_W.norm(), 1e-15);
      EXPECT_LT(s.wdot_WB_W.norm(), 1e-15);
    }
    // Just inside the ramps the motion leaves home smoothly: the envelope's velocity grows as
    // t^2 and its acceleration as t, so both vanish continuously at the ends.
    for (const double eps : {1e-4, 1e-6}) {
      EXPECT_LT(program.Evaluate(eps).w_WB_W.norm(), 30 * eps * eps);
      EXPECT_LT(program.Evaluate(7.0 - eps).w_WB_W.norm(), 30 * eps * eps);
      EXPECT_LT(program.Evaluate(eps).wdot_WB_W.norm(), 30 * eps);
      EXPECT_LT(program.Evaluate(7.0 - eps).wdot_WB_W.norm(), 30 * eps);
    }
    for (double t = 2.0; t <= 5.0; t += 0.1) {
      const RotationSample held = program.Evaluate(t), model = EvaluateMotion(m, t);
      EXPECT_LT(QuaternionDistance(held.q_WB, model.q_WB), 1e-15);
      EXPECT_TRUE(held.w_WB_W.isApprox(model.w_WB_W, 1e-14));
    }
  }
}

TEST(MotionProgram, RampDerivativesAreExact) {
  const MotionSpec m = ClassicalCone{DegToRad(10.0), 1.0};
  const MotionProgram program(m, RampTiming{1.5, 1.0, 1.5});
  for (double t = 0.05; t < 4.0; t += 0.0931) {
    const double h = 1e-6;
    const Eigen::Vector3d wdot = (program.Evaluate(t + h).w_WB_W - program.Evaluate(t - h).w_WB_W) / (2 * h);
    EXPECT_LT((program.Evaluate(t).wdot_WB_W - wdot).norm(), 1e-5);
    EXPECT_GE(program.Envelope(t), 0.0);
    EXPECT_LE(program.Envelope(t), 1.0);
  }
  EXPECT_DOUBLE_EQ(SmoothStep(0.5), 0.5);
  EXPECT_DOUBLE_EQ(program.Envelope(0.75), SmoothStep(0.5));
  EXPECT_DOUBLE_EQ(program.Envelope(4.0 - 0.75), SmoothStep(0.5));
}

}  // namespace
}  // namespace conelab
