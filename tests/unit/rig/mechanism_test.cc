// Mechanism probes on the twin: an error term of the device model, switched on alone, acts as
// its physics says it must.
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "core/math/units.h"
#include "rig/campaign.h"
#include "rig/twin/twin_rig.h"

namespace conelab::rig {
namespace {

// The mean over paired seeds of one 4 Hz classical cone (3.4 deg, 10 s window) read by `device`.
AxisStatistics Roll(const std::string& device, double settle_s) {
  Campaign c;
  c.replicates = 3;
  PlannedPoint p;
  p.point.motion = ClassicalCone{DegToRad(3.4), 4.0};
  p.point.periods = 40;
  p.point.settle_s = settle_s;
  p.device = {device, *ParseDeviceProfile(device)};
  p.seed = 2023;
  c.points.push_back(p);
  TwinRig rig({});
  const StatusOr<CampaignResult> r = RunCampaign(rig, c, 2, nullptr);
  EXPECT_TRUE(r.ok()) << r.status().ToString();
  std::vector<AxisResult> roll;
  for (const PointResult& run : r->results[0]) roll.push_back(*run.roll);
  return Summarize(roll);
}

TEST(Mechanism, GyroScaleFactorAsymmetryRectifiesIntoASteadyTiltOffsetLinearInIt) {
  // GIVEN bw-vg500 with its tuned gyro-element defects off and a scale-factor asymmetry delta of
  // 0, 125 and 500 ppm: under a cone each gyro sees a sinusoidal rate of amplitude W = w sin a,
  // and the asymmetry rectifies it into a constant rate error delta W / pi
  const std::string base = "bw-vg500:xy_tilt_mrad=0,yaw_lead_ms=0,gyro_asym_ppm=";
  const AxisStatistics none = Roll(base + "0", 20.0), some = Roll(base + "125", 20.0),
                       more = Roll(base + "500", 20.0);
  const AxisStatistics early = Roll(base + "0", 1.0), early_more = Roll(base + "500", 1.0);
  const double d1 = some.mean.tilt_offset_rad - none.mean.tilt_offset_rad;
  const double d4 = more.mean.tilt_offset_rad - none.mean.tilt_offset_rad;
  std::printf("roll offset change: 125 ppm %.4f deg, 500 ppm %.4f deg; early drift change at 500 "
              "ppm %.3f %%/s (delta w / pi: %.3f %%/s)\n",
              RadToDeg(d1), RadToDeg(d4),
              early_more.mean.relative_drift_pct_s - early.mean.relative_drift_pct_s,
              100 * 500e-6 * kTwoPi * 4.0 / kPi);
  // THEN once the filter has settled the constant rate error is balanced by the accelerometer's
  // correction: a steady tilt offset, linear in delta (the filter is linear in small errors), and
  // no drift; while it settles, the drift rises by a share of delta w / pi (0.4 %/s at 500 ppm)
  EXPECT_GT(std::fabs(d4), DegToRad(0.03));
  EXPECT_NEAR(d4, 4.0 * d1, 0.1 * std::fabs(d4));
  const double rectified_pct_s = 100 * 500e-6 * kTwoPi * 4.0 / kPi;
  const double early_rise = early_more.mean.relative_drift_pct_s - early.mean.relative_drift_pct_s;
  EXPECT_GT(early_rise, 0.2 * rectified_pct_s);
  EXPECT_LT(early_rise, rectified_pct_s);
  EXPECT_LT(std::fabs(more.mean.relative_drift_pct_s - none.mean.relative_drift_pct_s),
            0.25 * rectified_pct_s);
}

}  // namespace
}  // namespace conelab::rig
