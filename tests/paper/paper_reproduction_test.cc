// The paper's headline results (../shared/PAPER.md, Q. Yang et al. 2023), reproduced on the
// digital twin with the bw-vg500 profile. Frequencies are a subset of the presets' to keep the
// suite fast; `conelab sweep --preset ...` runs the whole grids.
#include <cmath>
#include <map>

#include <gtest/gtest.h>

#include "proto/convert/campaign_convert.h"
#include "rig/campaign.h"

namespace conelab {
namespace {

struct AxisMeans {
  rig::AxisStatistics roll, pitch;
};

std::map<double, AxisMeans> RunPreset(const std::string& preset, const std::vector<double>& freqs,
                                int replicates) {
  v1::CampaignSpec spec = *PresetCampaign(preset);
  EXPECT_TRUE(FilterCampaignFrequencies(freqs, &spec).ok());
  spec.set_replicates(replicates);
  const StatusOr<rig::Campaign> campaign = PlanCampaign(spec, DefaultGeometry());
  EXPECT_TRUE(campaign.ok()) << campaign.status().ToString();
  const StatusOr<rig::CampaignResult> result = rig::RunCampaign(*campaign, 2, nullptr);
  EXPECT_TRUE(result.ok()) << result.status().ToString();
  std::map<double, AxisMeans> out;
  for (size_t i = 0; i < campaign->points.size(); ++i) {
    std::vector<rig::AxisResult> roll, pitch;
    for (const rig::PointResult& r : result->results[i]) {
      if (r.roll) roll.push_back(*r.roll);
      if (r.pitch) pitch.push_back(*r.pitch);
    }
    const double f = FastestFrequency(campaign->points[i].point.motion);
    if (!roll.empty()) out[f].roll = rig::Summarize(roll);
    if (!pitch.empty()) out[f].pitch = rig::Summarize(pitch);
  }
  return out;
}

TEST(PaperFig8, ClassicalConeSensitivityShape) {
  const auto r = RunPreset("paper-classical", {0.1, 0.3, 0.5, 0.6, 3.4, 4.0}, 2);
  for (const double f : {0.1, 0.3, 0.5}) {
    // "> 98 % of the tilt perceived up to 0.5 Hz": S above 20 lg 0.98 = -0.175 dB.
    EXPECT_GT(r.at(f).roll.mean.sensitivity_db, -0.175) << f;
    EXPECT_GT(r.at(f).pitch.mean.sensitivity_db, -0.175) << f;
  }
  EXPECT_NEAR(r.at(0.6).roll.mean.sensitivity_db, 0.0, 0.1);
  // "beyond -4 dB at 3.4 Hz (< 63 %)"; "about -6 dB at 4 Hz (50 %)".
  EXPECT_LT(r.at(3.4).roll.mean.sensitivity_db, -4.0);
  EXPECT_LT(r.at(3.4).pitch.mean.sensitivity_db, -4.0);
  EXPECT_NEAR(r.at(4.0).roll.mean.sensitivity_db, -6.0, 0.3);
  EXPECT_NEAR(r.at(4.0).pitch.mean.sensitivity_db, -6.0, 0.3);
}

TEST(PaperFig11, RelativeDriftIsSmallAtLowFrequencyAndRisesAtFourHertz) {
  const auto r = RunPreset("paper-classical", {0.3, 0.5, 4.0}, 3);
  for (const double f : {0.3, 0.5}) {
    EXPECT_LT(std::fabs(r.at(f).roll.mean.relative_drift_pct_s), 0.02) << f;
  }
  // "about 0.1 %/s at 4 Hz" (classical cone).
  EXPECT_GT(r.at(4.0).roll.mean.relative_drift_pct_s, 0.04);
  EXPECT_LT(r.at(4.0).roll.mean.relative_drift_pct_s, 0.2);
}

TEST(PaperTable3, ConicalAndTurntableSensitivitiesAgreeWithinAQuarterDecibel) {
  const std::vector<double> freqs{0.1, 0.6, 1.0, 1.6, 2.0, 2.6, 3.0, 3.6, 4.0};
  const auto cone = RunPreset("paper-classical", freqs, 1);
  const auto table = RunPreset("paper-turntable", freqs, 1);
  for (const double f : freqs) {
    EXPECT_LT(std::fabs(cone.at(f).roll.mean.sensitivity_db - table.at(f).roll.mean.sensitivity_db), 0.26) << f;
    EXPECT_LT(std::fabs(cone.at(f).pitch.mean.sensitivity_db - table.at(f).pitch.mean.sensitivity_db), 0.26) << f;
  }
}

TEST(PaperTable2, ReplicateStandardDeviationsAreOfThePapersOrder) {
  // Table 2: std over five runs of order 1e-4..1e-3 for the inclinometer.
  const auto r = RunPreset("paper-classical", {0.1, 4.0}, 5);
  for (const double f : {0.1, 4.0}) {
    EXPECT_GT(r.at(f).roll.std.sensitivity_db, 1e-5) << f;
    EXPECT_LT(r.at(f).roll.std.sensitivity_db, 5e-3) << f;
  }
}

TEST(PaperAttitudeCone, DeflectionChangesSensitivityByLessThanATenthOfADecibel) {
  const auto classical = RunPreset("paper-classical", {1.0, 4.0}, 1);
  const auto attitude = RunPreset("paper-attitude", {1.0, 4.0}, 1);  // 0.1 and 1 deg, same freqs
  for (const double f : {1.0, 4.0}) {
    EXPECT_LT(std::fabs(attitude.at(f).roll.mean.sensitivity_db - classical.at(f).roll.mean.sensitivity_db), 0.1);
    EXPECT_LT(std::fabs(attitude.at(f).pitch.mean.sensitivity_db - classical.at(f).pitch.mean.sensitivity_db), 0.1);
  }
}

TEST(PaperDualCone, AttenuationIsSmallAtLowFrequencyAndLargeAtFourHertz) {
  v1::CampaignSpec spec = *PresetCampaign("paper-dual");
  google::protobuf::RepeatedPtrField<v1::TestPoint> kept;
  for (const v1::TestPoint& p : spec.points()) {
    if (p.freq_y_hz() == 1.0 && (p.freq_x_hz() == 0.2 || p.freq_x_hz() == 0.4 || p.freq_x_hz() == 4.0)) {
      *kept.Add() = p;
    }
  }
  spec.mutable_points()->Swap(&kept);
  spec.set_replicates(1);
  const StatusOr<rig::Campaign> c = PlanCampaign(spec, DefaultGeometry());
  ASSERT_TRUE(c.ok());
  const StatusOr<rig::CampaignResult> r = rig::RunCampaign(*c, 2, nullptr);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_GT(r->results[0][0].roll->sensitivity_db, -0.1);  // X at 0.2 Hz
  EXPECT_GT(r->results[1][0].roll->sensitivity_db, -0.1);  // X at 0.4 Hz
  EXPECT_LT(r->results[2][0].roll->sensitivity_db, -5.5);  // X at 4 Hz
}

}  // namespace
}  // namespace conelab
