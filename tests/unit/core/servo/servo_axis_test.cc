#include "core/servo/servo_axis.h"

#include <cmath>

#include <gtest/gtest.h>

#include "core/analysis/sine_fit.h"
#include "core/math/units.h"

namespace conelab {
namespace {

using Leg = ServoAxes<1>;
constexpr double kServoPeriod = 1e-3;

TEST(PidBank, ConditionalIntegrationStopsWindupInSaturation) {
  // GIVEN a PI whose output saturates
  PidGains g;
  g.kp = 1.0;
  g.ki = 10.0;
  g.output_limit = 1.0;
  PidBank<1> pid(g);
  const Eigen::Array<double, 1, 1> zero = Eigen::Array<double, 1, 1>::Zero();
  const Eigen::Array<double, 1, 1> big = Eigen::Array<double, 1, 1>::Constant(5.0);
  // WHEN the error stays large for a long time
  for (int k = 0; k < 10000; ++k) EXPECT_EQ(pid.Step(big, zero, 1e-3, zero)[0], 1.0);
  // THEN the integrator has not wound up (it stopped where the output saturated)
  EXPECT_LE(pid.integral()[0], 1.0);
  // AND the output leaves saturation as soon as the error reverses
  const Eigen::Array<double, 1, 1> minus = Eigen::Array<double, 1, 1>::Constant(-0.5);
  EXPECT_LT(pid.Step(minus, zero, 1e-3, zero)[0], 1.0);
}

TEST(ServoAxes, HoldsItsLoadAndSettlesOnAStepWithoutSteadyStateError) {
  const ActuatorParams a = DefaultLegActuator();
  ActuatorParams quiet = a;
  quiet.force_disturbance = 0.0;
  Leg leg(quiet, DefaultLegTuning(), Leg::Vec::Constant(0.7));
  // At rest under its load it does not sag (the integrators start loaded).
  for (int k = 0; k < 200; ++k) leg.Step(Leg::Vec::Constant(0.7), Leg::Vec::Zero(), kServoPeriod);
  EXPECT_NEAR(leg.position()[0], 0.7, 2 * a.encoder_resolution);
  // A 1 mm step settles to within two encoder counts.
  for (int k = 0; k < 2000; ++k) leg.Step(Leg::Vec::Constant(0.701), Leg::Vec::Zero(), kServoPeriod);
  EXPECT_NEAR(leg.position()[0], 0.701, 2 * a.encoder_resolution);
  EXPECT_NEAR(leg.velocity()[0], 0.0, 1e-4);
  EXPECT_LE(std::fabs(leg.current()[0]), a.current_max_a);
}

TEST(ServoAxes, EncoderQuantizesTheTruePosition) {
  const ActuatorParams a = DefaultLegActuator();
  Leg leg(a, DefaultLegTuning(), Leg::Vec::Constant(0.7), 3);
  for (int k = 0; k < 500; ++k) {
    leg.Step(Leg::Vec::Constant(0.7 + 0.01 * std::sin(k * 0.01)), Leg::Vec::Zero(), kServoPeriod);
    const double x = leg.position()[0], e = leg.encoder()[0];
    EXPECT_GE(x - e, 0.0);
    EXPECT_LT(x - e, a.encoder_resolution);
    EXPECT_NEAR(std::round(e / a.encoder_resolution) * a.encoder_resolution, e, 1e-15);
  }
}

// Closed-loop response of one leg to a sine setpoint at f: gain and phase of position/setpoint.
std::pair<double, double> Response(double f) {
  ActuatorParams a = DefaultLegActuator();
  a.force_disturbance = 0.0;
  Leg leg(a, DefaultLegTuning(), Leg::Vec::Constant(0.7));
  const double amplitude = 0.002, settle = 2.0, window = std::max(2.0, 10.0 / f);
  SineFitter command(f, settle, settle + window), actual(f, settle, settle + window);
  for (int k = 0; k * kServoPeriod < settle + window + 0.01; ++k) {
    const double t = k * kServoPeriod;
    const double x = 0.7 + amplitude * std::sin(kTwoPi * f * t);
    leg.Step(Leg::Vec::Constant(x), Leg::Vec::Zero(), kServoPeriod);
    command.Add(t, x);
    actual.Add(t + kServoPeriod, leg.position()[0]);
  }
  const SineFit c = *command.Solve(), r = *actual.Solve();
  return {r.amplitude / c.amplitude, WrapAngle(r.phase_rad - c.phase_rad)};
}

TEST(ServoAxes, AttenuationAndPhaseLagGrowWithFrequency) {
  double previous_gain = 1.01, previous_phase = 0.01;
  for (const double f : {0.1, 1.0, 2.0, 4.0, 8.0}) {
    const auto [gain, phase] = Response(f);
    EXPECT_LT(gain, previous_gain) << f;
    EXPECT_LT(phase, previous_phase) << f;
    previous_gain = gain;
    previous_phase = phase;
  }
  // Low frequency: tracks; the documented bandwidth: -3 dB between 5 and 8 Hz.
  EXPECT_NEAR(Response(0.1).first, 1.0, 1e-3);
  EXPECT_GT(Response(5.0).first, 1.0 / std::sqrt(2.0));
  EXPECT_LT(Response(8.0).first, 1.0 / std::sqrt(2.0));
}

TEST(ValidateServo, NamesTheBadParameter) {
  ActuatorParams a = DefaultLegActuator();
  a.inductance_h = -1;
  EXPECT_NE(ValidateServo(a, DefaultLegTuning(), 1e-3).message().find("inductance_h"),
            std::string::npos);
  EXPECT_NE(ValidateServo(DefaultLegActuator(), DefaultLegTuning(), 1.3e-4).message().find(
                "whole number"),
            std::string::npos);
  EXPECT_TRUE(ValidateServo(DefaultTurntableActuator(), DefaultTurntableTuning(), 1e-3).ok());
}

}  // namespace
}  // namespace conelab
