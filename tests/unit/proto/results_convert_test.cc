// Results on the wire: one run's axes round-trip between SI and the wire's degrees, and a point's
// statistics are rig::Summarize's (mean and Bessel std), computed once, in SI.
#include "proto/convert/results_convert.h"

#include <cmath>

#include <gtest/gtest.h>

#include "core/math/units.h"

namespace conelab {
namespace {

rig::AxisResult AxisRun(double s_db, double amplitude_deg) {
  rig::AxisResult a;
  a.frequency_hz = 2.0;
  a.command_amplitude_rad = DegToRad(4.0);
  a.platform_amplitude_rad = DegToRad(amplitude_deg);
  a.sensor_amplitude_rad = DegToRad(amplitude_deg) * std::pow(10.0, s_db / 20.0);
  a.sensitivity_db = s_db;
  a.phase_rad = DegToRad(-30.0);
  a.relative_drift_pct_s = 0.05;
  a.residual_rms_rad = 1e-5;
  a.tracking_gain = 0.97;
  a.tracking_phase_rad = DegToRad(-3.0);
  a.platform_drift_rad_s = 1e-6;
  a.sensor_drift_rad_s = 2e-6;
  a.tilt_offset_rad = DegToRad(0.01);
  a.sensitivity_u_db = {3e-4, 4e-5, 0.0, 0.0};
  a.phase_u_rad = {DegToRad(0.002), DegToRad(5e-5), DegToRad(0.4), 0.0};
  a.relative_drift_u_pct_s = {0.03, 0.0, 0.0, 0.0};
  a.tilt_offset_u_rad = {DegToRad(0.006), DegToRad(3e-6), 0.0, 0.0};
  return a;
}

TEST(ResultsConvert, AnAxisRoundTripsThroughTheWire) {
  const rig::AxisResult a = AxisRun(-0.5, 3.9);
  const v1::AxisResult m = AxisResultMessage("roll", 2, a);
  EXPECT_EQ(m.axis(), "roll");
  EXPECT_EQ(m.replicate(), 2);
  EXPECT_DOUBLE_EQ(m.platform_amplitude_deg(), 3.9);
  EXPECT_DOUBLE_EQ(m.phase_deg(), -30.0);
  const rig::AxisResult back = AxisResultFromMessage(m);
  EXPECT_DOUBLE_EQ(back.platform_amplitude_rad, a.platform_amplitude_rad);
  EXPECT_DOUBLE_EQ(back.sensor_amplitude_rad, a.sensor_amplitude_rad);
  EXPECT_DOUBLE_EQ(back.phase_rad, a.phase_rad);
  EXPECT_DOUBLE_EQ(back.tracking_phase_rad, a.tracking_phase_rad);
  EXPECT_DOUBLE_EQ(back.sensor_drift_rad_s, a.sensor_drift_rad_s);
  EXPECT_EQ(back.sensitivity_db, a.sensitivity_db);
  EXPECT_EQ(back.relative_drift_pct_s, a.relative_drift_pct_s);
  // The uncertainties: combined (k = 1) and expanded (k = 2) on the wire, the budget back.
  EXPECT_DOUBLE_EQ(m.phase_u_deg(), std::hypot(std::hypot(0.002, 5e-5), 0.4));
  EXPECT_DOUBLE_EQ(m.uncertainty().phase_deg().expanded(), 2 * m.phase_u_deg());
  EXPECT_DOUBLE_EQ(m.relative_drift_u_pct_s(), 0.03);
  EXPECT_DOUBLE_EQ(m.tilt_offset_deg(), 0.01);
  EXPECT_DOUBLE_EQ(back.phase_u_rad.time_skew, a.phase_u_rad.time_skew);
  EXPECT_DOUBLE_EQ(back.sensitivity_u_db.pose, a.sensitivity_u_db.pose);
  EXPECT_DOUBLE_EQ(back.tilt_offset_u_rad.fit, a.tilt_offset_u_rad.fit);
}

TEST(ResultsConvert, PointStatisticsAreTheMeanAndBesselStdOfEachAxis) {
  // Three replicates of S: -0.4, -0.5, -0.9 dB: mean -0.6, sample std sqrt(0.07) (n - 1).
  v1::PointResult p;
  int r = 0;
  for (const double s : {-0.4, -0.5, -0.9}) {
    *p.add_runs() = AxisResultMessage("roll", r, AxisRun(s, 4.0 + 0.1 * r));
    ++r;
  }
  *p.add_runs() = AxisResultMessage("pitch", 0, AxisRun(-1.0, 4.0));
  SummarizePoint(&p);
  ASSERT_EQ(p.stats_size(), 2);
  const v1::AxisStatistics& roll = p.stats(0);
  EXPECT_EQ(roll.axis(), "roll");
  EXPECT_EQ(roll.replicates(), 3);
  EXPECT_NEAR(roll.sensitivity_db(), -0.6, 1e-15);
  EXPECT_NEAR(roll.sensitivity_db_std(), std::sqrt(0.07), 1e-15);
  EXPECT_NEAR(roll.platform_amplitude_deg(), 4.1, 1e-13);
  EXPECT_NEAR(roll.platform_amplitude_deg_std(), 0.1, 1e-13);
  EXPECT_NEAR(roll.phase_deg(), -30.0, 1e-13);
  EXPECT_EQ(p.stats(1).axis(), "pitch");
  EXPECT_EQ(p.stats(1).replicates(), 1);
  // The mean's budget: Type A s / sqrt(3), the fits' 3e-4 / sqrt(3), the pose term as it was;
  // combined from the larger of the two random terms.
  const v1::Uncertainty& u = roll.uncertainty().sensitivity_db();
  EXPECT_NEAR(u.type_a(), std::sqrt(0.07 / 3), 1e-15);
  EXPECT_NEAR(u.fit(), 3e-4 / std::sqrt(3.0), 1e-15);
  EXPECT_NEAR(u.pose(), 4e-5, 1e-15);
  EXPECT_NEAR(roll.sensitivity_u_db(), std::hypot(std::sqrt(0.07 / 3), 4e-5), 1e-15);
  // Type A dominates: Welch-Satterthwaite gives (u_c / u_A)^4 (n - 1) = 2.0000003 degrees of
  // freedom, Student's t at 95.45 % for 2 is 4.53 (JCGM 100, table G.2).
  EXPECT_NEAR(u.dof(), 2.0, 1e-5);
  EXPECT_EQ(u.coverage_factor(), 4.53);
  EXPECT_DOUBLE_EQ(u.expanded(), 4.53 * roll.sensitivity_u_db());
}

}  // namespace
}  // namespace conelab
