#include "core/kinematics/envelope.h"

#include <algorithm>

#include <gtest/gtest.h>

#include "core/kinematics/stewart_kinematics.h"
#include "core/math/units.h"
#include "core/motion/pivot.h"

namespace conelab {
namespace {

const Eigen::Vector3d kPivot(0.0, 0.0, 0.1);

TEST(CapabilityEnvelope, NeverGrowsWithFrequency) {
  const StewartGeometry g = DefaultGeometry();
  double previous = 1e9;
  for (double f = 0.1; f <= 8.0; f += 0.3) {
    const EnvelopeResult r = CapabilityEnvelope(g, ClassicalCone{0.0, f}, kPivot);
    EXPECT_LE(r.max_amplitude_rad, previous + 1e-9) << f;
    previous = r.max_amplitude_rad;
  }
}

TEST(CapabilityEnvelope, TheBindingLimitHoldsAtTheMaximumAndBreaksJustAbove) {
  const StewartGeometry g = DefaultGeometry();
  for (const double f : {0.1, 1.0, 2.5, 4.0, 12.0}) {
    const MotionSpec cone = ClassicalCone{0.0, f};
    const EnvelopeResult r = CapabilityEnvelope(g, cone, kPivot);
    const LimitCheck at = CheckSteadyStateLimits(g, WithAmplitude(cone, r.max_amplitude_rad), kPivot);
    EXPECT_TRUE(at.stroke_ok && at.speed_ok && at.acceleration_ok) << f;
    const LimitCheck above =
        CheckSteadyStateLimits(g, WithAmplitude(cone, r.max_amplitude_rad + 1e-5), kPivot);
    switch (r.limiting) {
      case EnvelopeLimit::kStroke: EXPECT_FALSE(above.stroke_ok); break;
      case EnvelopeLimit::kLegSpeed: EXPECT_FALSE(above.speed_ok); break;
      case EnvelopeLimit::kLegAcceleration: EXPECT_FALSE(above.acceleration_ok); break;
      case EnvelopeLimit::kMotionRange: FAIL() << "a real hexapod binds before 45 deg"; break;
    }
  }
}

TEST(CapabilityEnvelope, DefaultHexapodRunsThePaperCones) {
  // The paper: 10 deg at low frequency, reduced as the frequency grows, tested up to 4 Hz.
  const StewartGeometry g = DefaultGeometry();
  for (const double f : {0.1, 0.5, 1.0}) {
    EXPECT_GE(RadToDeg(CapabilityEnvelope(g, ClassicalCone{0.0, f}, kPivot).max_amplitude_rad), 10.0);
  }
  const EnvelopeResult at4 = CapabilityEnvelope(g, ClassicalCone{0.0, 4.0}, kPivot);
  EXPECT_GT(RadToDeg(at4.max_amplitude_rad), 2.0);
  EXPECT_LT(RadToDeg(at4.max_amplitude_rad), 10.0);
  // Low frequency is stroke-bound; 4 Hz is bound by the actuators.
  EXPECT_EQ(CapabilityEnvelope(g, ClassicalCone{0.0, 0.1}, kPivot).limiting, EnvelopeLimit::kStroke);
  EXPECT_NE(at4.limiting, EnvelopeLimit::kStroke);
}

TEST(CapabilityEnvelope, StrokeLimitIsIndependentOfFrequencyAndSpeedLimitScalesInversely) {
  const StewartGeometry g = DefaultGeometry();
  EnvelopeOptions every;
  every.every_limit = true;
  const EnvelopeResult slow = CapabilityEnvelope(g, ClassicalCone{0.0, 0.2}, kPivot, every);
  const EnvelopeResult fast = CapabilityEnvelope(g, ClassicalCone{0.0, 3.0}, kPivot, every);
  EXPECT_NEAR(slow.stroke_max_rad, fast.stroke_max_rad, 1e-6);
  // Leg speed of a small cone is ~ amplitude * frequency: doubling f halves the amplitude.
  const EnvelopeResult f3 = CapabilityEnvelope(g, ClassicalCone{0.0, 6.0}, kPivot, every);
  EXPECT_NEAR(f3.leg_speed_max_rad / fast.leg_speed_max_rad, 0.5, 0.02);
}

TEST(CapabilityEnvelope, SearchingOnlyTheBindingLimitGivesTheSameEnvelopeBitForBit) {
  // The exhaustive search (every limit to full resolution) is the reference.
  const StewartGeometry g = DefaultGeometry();
  EnvelopeOptions every;
  every.every_limit = true;
  std::vector<MotionSpec> motions;
  for (const double f : {0.05, 0.1, 0.4, 1.0, 1.7, 2.5, 4.0, 7.0, 15.0}) {
    motions.push_back(ClassicalCone{0.0, f});
    motions.push_back(TurntableSwing{SwingAxis::kPitch, 0.0, f});
  }
  motions.push_back(DualFrequencyCone{0.0, 4.0, 0.1});
  motions.push_back(DualFrequencyCone{0.0, 0.5, 2.0});
  for (const Eigen::Vector3d& pivot : {kPivot, Eigen::Vector3d(0.05, -0.02, 0.4)}) {
    for (const MotionSpec& m : motions) {
      const EnvelopeResult fast = CapabilityEnvelope(g, m, pivot);
      const EnvelopeResult reference = CapabilityEnvelope(g, m, pivot, every);
      EXPECT_EQ(fast.max_amplitude_rad, reference.max_amplitude_rad) << FastestFrequency(m);
      EXPECT_EQ(fast.limiting, reference.limiting) << FastestFrequency(m);
      // The limits that do not bind report a lower bound of their own maximum.
      EXPECT_LE(fast.stroke_max_rad, reference.stroke_max_rad);
      EXPECT_LE(fast.leg_speed_max_rad, reference.leg_speed_max_rad);
      EXPECT_LE(fast.leg_acceleration_max_rad, reference.leg_acceleration_max_rad);
    }
  }
}

TEST(CapabilityEnvelope, WorksForEveryMotionKind) {
  const StewartGeometry g = DefaultGeometry();
  const std::vector<MotionSpec> motions = {
      AttitudeCone{ClassicalCone{0.0, 1.0}, EulerZyx{DegToRad(1.0), 0, 0}},
      DualFrequencyCone{0.0, 2.0, 1.0},
      TurntableSwing{SwingAxis::kRoll, 0.0, 1.0},
  };
  for (const MotionSpec& m : motions) {
    const EnvelopeResult r = CapabilityEnvelope(g, m, kPivot);
    EXPECT_GT(r.max_amplitude_rad, DegToRad(1.0));
    EXPECT_LT(r.max_amplitude_rad, kMaxConeAngle_rad);
  }
  // The attitude cone's platform draws the classical cone: same envelope.
  EXPECT_DOUBLE_EQ(CapabilityEnvelope(g, motions[0], kPivot).max_amplitude_rad,
                   CapabilityEnvelope(g, ClassicalCone{0.0, 1.0}, kPivot).max_amplitude_rad);
}

TEST(MotionProgram, RampedRunAtTheEnvelopeStaysWithinLimitsUpToTheRampTransient) {
  // GIVEN a cone at the envelope maximum, ramped in and out over two periods
  const StewartGeometry g = DefaultGeometry();
  const double f = 3.0;
  const EnvelopeResult r = CapabilityEnvelope(g, ClassicalCone{0.0, f}, kPivot);
  const MotionProgram program(ClassicalCone{r.max_amplitude_rad, f}, RampTiming{2 / f, 2 / f, 2 / f});
  double max_speed = 0, max_acc = 0;
  for (double t = 0; t <= program.timing().total_s(); t += 1e-4) {
    const LegMotion legs =
        LegMotionOf(g, PoseAboutPivot(program.Evaluate(t), g.HomePose().p_BP_B, kPivot));
    max_speed = std::max(max_speed, legs.speed_m_s.cwiseAbs().maxCoeff());
    max_acc = std::max(max_acc, legs.acceleration_m_s2.cwiseAbs().maxCoeff());
  }
  // THEN speed and acceleration stay bounded, within 3 % of the limits
  EXPECT_LE(max_speed, 1.03 * g.leg_speed_max_m_s);
  EXPECT_LE(max_acc, 1.03 * g.leg_acceleration_max_m_s2);
}

}  // namespace
}  // namespace conelab
