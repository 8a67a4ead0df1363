// The paper's headline results (../shared/PAPER.md, Q. Yang et al. 2023), reproduced on the
// digital twin with the bw-vg500 profile. Frequencies are a subset of the presets' to keep the
// suite fast; `conelab sweep --preset ...` runs the whole grids.
#include <cmath>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "rig/plan.h"
#include "rig/campaign.h"
#include "rig/twin/twin_rig.h"

namespace conelab {
namespace {

struct AxisMeans {
  rig::AxisStatistics roll, pitch;
  bool has_roll = false, has_pitch = false;  // a turntable swing has one axis
};

// Per test point of the spec, in order: its fastest frequency and the replicate statistics.
std::vector<std::pair<double, AxisMeans>> RunSpec(const v1::CampaignSpec& spec) {
  const StatusOr<rig::Campaign> campaign = PlanCampaign(spec, rig::TwinCapabilities());
  EXPECT_TRUE(campaign.ok()) << campaign.status().ToString();
  if (!campaign.ok()) return {};
  rig::TwinRig twin({});
  const StatusOr<rig::CampaignResult> result = rig::RunCampaign(twin, *campaign, 2, nullptr);
  EXPECT_TRUE(result.ok()) << result.status().ToString();
  if (!result.ok()) return {};
  std::vector<std::pair<double, AxisMeans>> out;
  for (size_t i = 0; i < campaign->points.size(); ++i) {
    std::vector<rig::AxisResult> roll, pitch;
    for (const rig::PointResult& r : result->results[i]) {
      if (r.roll) roll.push_back(*r.roll);
      if (r.pitch) pitch.push_back(*r.pitch);
    }
    AxisMeans m;
    m.has_roll = !roll.empty();
    m.has_pitch = !pitch.empty();
    if (m.has_roll) m.roll = rig::Summarize(roll);
    if (m.has_pitch) m.pitch = rig::Summarize(pitch);
    out.emplace_back(FastestFrequency(campaign->points[i].point.motion), m);
  }
  return out;
}

v1::CampaignSpec Preset(const std::string& preset, const std::vector<double>& freqs,
                        int replicates) {
  v1::CampaignSpec spec = *PresetCampaign(preset);
  EXPECT_TRUE(FilterCampaignFrequencies(freqs, &spec).ok());
  spec.set_replicates(replicates);
  return spec;
}

std::map<double, AxisMeans> RunPreset(const std::string& preset, const std::vector<double>& freqs,
                                int replicates) {
  std::map<double, AxisMeans> out;
  // Points at the same frequency (a preset's roll and pitch swings) merge their axes.
  for (const auto& [f, m] : RunSpec(Preset(preset, freqs, replicates))) {
    if (m.has_roll) out[f].roll = m.roll;
    if (m.has_pitch) out[f].pitch = m.pitch;
  }
  return out;
}

// The mean over test points of an axis's replicate-mean relative drift [%/s]. One run's drift
// over a 4 Hz window (1.25 s) scatters by about 0.1 %/s (the gyro's angle random walk), so the
// paper's figures are checked on bands of neighbouring points: five points x five replicates.
double BandDrift(const std::vector<std::pair<double, AxisMeans>>& points, size_t first,
                 size_t count, bool roll) {
  double sum = 0.0;
  for (size_t i = first; i < first + count; ++i) {
    sum += (roll ? points[i].second.roll : points[i].second.pitch).mean.relative_drift_pct_s;
  }
  return sum / static_cast<double>(count);
}

const std::vector<double> kLowBand{0.1, 0.2, 0.3, 0.4, 0.5};
const std::vector<double> kHighBand{3.6, 3.7, 3.8, 3.9, 4.0};

std::vector<double> LowAndHighBands() {
  std::vector<double> f = kLowBand;
  f.insert(f.end(), kHighBand.begin(), kHighBand.end());
  return f;
}

// The same seed for every (classical or attitude) test point at the same frequency: the
// deflections are then compared on the same sensor noise (paired), so their difference is the
// deflection's effect alone.
void SeedByFrequency(v1::CampaignSpec* spec) {
  for (v1::TestPoint& p : *spec->mutable_points()) {
    p.set_seed(1000 + static_cast<uint64_t>(std::lround(10.0 * p.freq_hz())));
  }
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

TEST(PaperFig11, RelativeDriftIsSmallAtLowFrequencyAndRisesToATenthOfAPercentAt4Hz) {
  const auto cone = RunSpec(Preset("paper-classical", LowAndHighBands(), 5));
  ASSERT_EQ(cone.size(), 10u);
  for (const bool roll : {true, false}) {
    const double low = BandDrift(cone, 0, 5, roll), high = BandDrift(cone, 5, 5, roll);
    // "small at low frequency"; "rises with frequency ... about 0.1 %/s at 4 Hz" (both axes).
    EXPECT_LT(std::fabs(low), 0.025) << roll;
    EXPECT_GT(high, 0.06) << roll;
    EXPECT_LT(high, 0.16) << roll;
    EXPECT_GT(high, 3.0 * std::fabs(low)) << roll;
  }
}

TEST(PaperFig11, TurntableDriftIsSmallAndFlat) {
  const auto table = RunSpec(Preset("paper-turntable", LowAndHighBands(), 5));
  ASSERT_EQ(table.size(), 20u);  // roll swings, then pitch swings
  EXPECT_LT(std::fabs(BandDrift(table, 0, 5, true)), 0.02);
  EXPECT_LT(std::fabs(BandDrift(table, 5, 5, true)), 0.04);
  EXPECT_LT(std::fabs(BandDrift(table, 10, 5, false)), 0.02);
  EXPECT_LT(std::fabs(BandDrift(table, 15, 5, false)), 0.04);
}

TEST(PaperFig13, OneDegreeDeflectionAboutXRaisesTheRollDriftOnly) {
  v1::CampaignSpec spec = Preset("paper-classical", kHighBand, 5);
  const v1::CampaignSpec attitude = Preset("paper-attitude", kHighBand, 5);  // 0.1 deg, then 1 deg
  for (const v1::TestPoint& p : attitude.points()) *spec.add_points() = p;
  SeedByFrequency(&spec);
  const auto r = RunSpec(spec);
  ASSERT_EQ(r.size(), 15u);
  const double roll0 = BandDrift(r, 0, 5, true), roll01 = BandDrift(r, 5, 5, true),
               roll1 = BandDrift(r, 10, 5, true);
  // "0.1 deg really close to the classical cone"; "the roll drift obvious at 1 deg (about
  // 0.2 %/s at 4 Hz)"; "the pitch drift small and stable".
  EXPECT_LT(std::fabs(roll01 - roll0), 0.03);
  EXPECT_GT(roll1 - roll0, 0.06);
  EXPECT_GT(roll1, 0.14);
  EXPECT_LT(roll1, 0.3);
  EXPECT_LT(std::fabs(BandDrift(r, 10, 5, false) - BandDrift(r, 0, 5, false)), 0.03);
}

TEST(PaperFig13, TheGyroElementsTiltAndLeadAreWhatMakeTheDrift) {
  // docs/device.md: most of the classical drift comes from the x/y gyro element's tilt, the
  // deflection's from the yaw element's lead. Without both the deflection changes nothing, and the
  // cone's drift falls by more than 0.04 %/s on both axes.
  v1::CampaignSpec spec = Preset("paper-classical", kHighBand, 5);
  const v1::CampaignSpec attitude = Preset("paper-attitude", kHighBand, 5);
  // The 1 deg points.
  for (int i = 5; i < attitude.points_size(); ++i) *spec.add_points() = attitude.points(i);
  SeedByFrequency(&spec);
  const auto with = RunSpec(spec);
  spec.set_device("bw-vg500:xy_tilt_mrad=0,yaw_lead_ms=0");
  const auto without = RunSpec(spec);
  ASSERT_EQ(with.size(), 10u);
  ASSERT_EQ(without.size(), 10u);
  EXPECT_LT(std::fabs(BandDrift(without, 5, 5, true) - BandDrift(without, 0, 5, true)), 0.02);
  for (const bool roll : {true, false}) {
    EXPECT_LT(BandDrift(without, 0, 5, roll), BandDrift(with, 0, 5, roll) - 0.04) << roll;
  }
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
  const auto r = RunSpec(spec);
  ASSERT_EQ(r.size(), 3u);
  EXPECT_GT(r[0].second.roll.mean.sensitivity_db, -0.1);  // X at 0.2 Hz
  EXPECT_GT(r[1].second.roll.mean.sensitivity_db, -0.1);  // X at 0.4 Hz
  EXPECT_LT(r[2].second.roll.mean.sensitivity_db, -5.5);  // X at 4 Hz
}

}  // namespace
}  // namespace conelab
