// The analysis's truths on the twin: a sinusoid the motion contains does not leak into the drift,
// and each figure's stated uncertainty agrees with a Monte Carlo over seeds (JCGM 101's check of
// a propagated budget).
#include <cmath>
#include <cstdio>
#include <vector>

#include <gtest/gtest.h>

#include "core/analysis/sine_fit.h"
#include "core/analysis/statistics.h"
#include "core/math/units.h"
#include "rig/campaign.h"
#include "rig/twin/simulation.h"
#include "rig/twin/twin_rig.h"

namespace conelab::rig {
namespace {

TEST(Analysis, ACrossCouplingTheMotionContainsLeavesTheDriftAlone) {
  // GIVEN a 2:1 dual cone (X 2 Hz, Y 1 Hz) over a 3 s window, read by the ideal device and by one
  // whose axes each see 1 % of the other's tilt: roll then carries 1 % of the 1 Hz pitch motion
  const DualFrequencyCone cone{DegToRad(3.0), 2.0, 1.0};
  auto run = [&](const char* device, std::vector<TiltReading>* readings) {
    SimulatedPoint p;
    p.point.motion = cone;
    p.point.periods = 3;  // of the slowest component: 3 s
    p.device = *ParseDeviceProfile(device);
    PointObserver observer;
    observer.on_tilt = [&](const TiltReading& r) { readings->push_back(r); };
    StatusOr<PointResult> r = RunSimulatedPoint(p, &observer);
    EXPECT_TRUE(r.ok()) << r.status().ToString();
    return *r;
  };
  std::vector<TiltReading> clean, coupled;
  const PointResult ideal = run("ideal", &clean);
  const PointResult crossed = run("ideal:cross=0.01", &coupled);
  // THEN the drift is the ideal device's (none), to the estimator's floor, and so is S: the 1 Hz
  // component is fitted as what it is
  EXPECT_LT(std::fabs(ideal.roll->relative_drift_pct_s), 1e-4);
  EXPECT_LT(std::fabs(crossed.roll->relative_drift_pct_s - ideal.roll->relative_drift_pct_s), 1e-4);
  EXPECT_LT(std::fabs(crossed.pitch->relative_drift_pct_s - ideal.pitch->relative_drift_pct_s),
            1e-4);
  EXPECT_LT(std::fabs(crossed.roll->sensitivity_db - ideal.roll->sensitivity_db), 1e-4);
  // AND a fit at the axis frequency alone (what the analysis did before) reads false drift from
  // the same readings: the injection is real, and would have shown
  TestPointSpec spec;
  spec.motion = cone;
  spec.periods = 3;
  const Timeline t = TimelineOf(spec);
  auto single_frequency_drift = [&](const std::vector<TiltReading>& readings) {
    SineFitter fit(2.0, t.window_start_s, t.window_start_s + t.window_s);
    for (const TiltReading& r : readings) fit.Add(r.t_s, r.roll_rad);
    return 100.0 * fit.Solve()->drift_per_s / ideal.roll->platform_amplitude_rad;
  };
  EXPECT_GT(std::fabs(single_frequency_drift(coupled) - single_frequency_drift(clean)), 0.01);
}

// The Monte Carlo: `replicates` seeds of one point.
std::vector<AxisResult> Replicates(const MotionSpec& motion, int periods, double settle_s,
                                   int replicates) {
  Campaign c;
  c.replicates = replicates;
  PlannedPoint p;
  p.point.motion = motion;
  p.point.periods = periods;
  p.point.settle_s = settle_s;
  p.device = {"bw-vg500", *ParseDeviceProfile("bw-vg500")};
  p.seed = 2026;
  c.points.push_back(p);
  TwinRig rig({});
  StatusOr<CampaignResult> r = RunCampaign(rig, c, 2, nullptr);
  EXPECT_TRUE(r.ok()) << r.status().ToString();
  std::vector<AxisResult> out;
  for (const PointResult& run : r->results[0]) out.push_back(*run.roll), out.push_back(*run.pitch);
  return out;
}

// 60 seeds of a 4 Hz classical cone (bw-vg500, a 10 s window after 20 s of settling), run once.
const std::vector<AxisResult>& FourHertzRuns() {
  static const std::vector<AxisResult> runs =
      Replicates(ClassicalCone{DegToRad(3.4), 4.0}, 40, 20.0, 60);
  return runs;
}

// The scatter of a figure over the runs against the root mean square of the uncertainty each run
// states for it (one axis: every other entry).
double BudgetOverScatter(const std::vector<AxisResult>& runs, int axis,
                         double AxisResult::*value, Uncertainty AxisResult::*u) {
  std::vector<double> values;
  double u2 = 0.0;
  for (size_t i = static_cast<size_t>(axis); i < runs.size(); i += 2) {
    values.push_back(runs[i].*value);
    u2 += (runs[i].*u).fit * (runs[i].*u).fit;
  }
  return std::sqrt(u2 / static_cast<double>(values.size())) / SampleStd(values);
}

TEST(Analysis, EachRunsStatedUncertaintyAgreesWithTheScatterOverSeeds) {
  // GIVEN 60 seeds of a 4 Hz classical cone (bw-vg500, 10 s window after 20 s of settling)
  const int n = 60;
  const std::vector<AxisResult>& runs = FourHertzRuns();
  // THEN each run's fit uncertainty of S and phase predicts the scatter of S and phase over the
  // seeds, within the scatter's own standard error (1 / sqrt(2 (n - 1)) = 9 %: 3 of them)
  const double tolerance = 3.0 / std::sqrt(2.0 * (n - 1));
  for (const int axis : {0, 1}) {
    const double s = BudgetOverScatter(runs, axis, &AxisResult::sensitivity_db,
                                       &AxisResult::sensitivity_u_db);
    const double phase =
        BudgetOverScatter(runs, axis, &AxisResult::phase_rad, &AxisResult::phase_u_rad);
    std::printf("axis %d: u/scatter S %.3f, phase %.3f\n", axis, s, phase);
    EXPECT_NEAR(s, 1.0, tolerance) << "axis " << axis;
    EXPECT_NEAR(phase, 1.0, tolerance) << "axis " << axis;
  }
}

TEST(Analysis, TheMeanOfFiveReplicatesStatesWhatItsScatterShows) {
  // GIVEN 60 seeds of the same point, taken as 12 campaigns of 5 replicates (the paper's count)
  const int n = 60, k = 5;
  const std::vector<AxisResult>& runs = FourHertzRuns();
  for (const int axis : {0, 1}) {
    std::vector<double> means;
    double u2 = 0.0;
    for (int g = 0; g < n / k; ++g) {
      std::vector<AxisResult> group;
      for (int r = 0; r < k; ++r) group.push_back(runs[static_cast<size_t>(2 * (g * k + r) + axis)]);
      const AxisStatistics stats = Summarize(group);
      means.push_back(stats.mean.relative_drift_pct_s);
      const double u = stats.mean.relative_drift_u_pct_s.Combined();
      u2 += u * u / (n / k);
    }
    // THEN the drift's combined uncertainty of a mean (Type A or the fits', the larger) is the
    // scatter of such means, within that scatter's standard error over 12 means (21 %: 2.5 of
    // them, and the larger-of-two makes it a little conservative)
    const double ratio = std::sqrt(u2) / SampleStd(means);
    std::printf("axis %d: drift u/scatter of 5-replicate means %.3f\n", axis, ratio);
    EXPECT_GT(ratio, 1.0 - 2.5 * 0.21) << "axis " << axis;
    EXPECT_LT(ratio, 1.0 + 2.5 * 0.21) << "axis " << axis;
  }
}

}  // namespace
}  // namespace conelab::rig
