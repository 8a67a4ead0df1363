#include "proto/convert/campaign_convert.h"

#include <gtest/gtest.h>

#include "core/math/units.h"
#include "proto/convert/json_message.h"

namespace conelab {
namespace {

StatusOr<rig::Campaign> PlanJson(const std::string& json) {
  v1::CampaignSpec spec;
  const Status parsed = ParseJsonMessage(json, "spec", &spec);
  if (!parsed.ok()) return parsed;
  return PlanCampaign(spec, DefaultGeometry());
}

TEST(PlanCampaign, ResolvesAutomaticAnglesFromTheEnvelope) {
  const StatusOr<rig::Campaign> c = PlanJson(
      R"({"points": [{"motion": "MOTION_CLASSICAL", "freq_hz": 0.5, "auto_angle": {"max_deg": 10}},
                     {"motion": "MOTION_CLASSICAL", "freq_hz": 4, "auto_angle": {"max_deg": 10}}],
          "replicates": 2})");
  ASSERT_TRUE(c.ok()) << c.status().ToString();
  EXPECT_EQ(c->replicates, 2);
  EXPECT_DOUBLE_EQ(MotionAmplitude(c->points[0].point.motion), DegToRad(10.0));
  const EnvelopeResult env =
      CapabilityEnvelope(DefaultGeometry(), ClassicalCone{0, 4.0}, c->points[1].point.pivot_P);
  EXPECT_DOUBLE_EQ(MotionAmplitude(c->points[1].point.motion), 0.95 * env.max_amplitude_rad);
  EXPECT_NE(c->points[0].seed, c->points[1].seed);
}

TEST(PlanCampaign, ErrorsNameTheFieldPathAndRange) {
  struct Case {
    std::string json, needle;
  };
  for (const Case& k : std::vector<Case>{
           {R"({"points": []})", "at least one point"},
           {R"({"points": [{"motion": "MOTION_CLASSICAL", "freq_hz": -1, "cone_angle_deg": 1}]})",
            "points[0].freq_hz must be in (0, 100] Hz"},
           {R"({"points": [{"motion": "MOTION_CLASSICAL", "freq_hz": 1}]})",
            "points[0].needs cone_angle_deg or auto_angle"},
           {R"({"points": [{"motion": "MOTION_CLASSICAL", "freq_hz": 4, "cone_angle_deg": 9}]})",
            "limit: leg_speed"},
           {R"({"points": [{"motion": "MOTION_TURNTABLE", "freq_hz": 1, "cone_angle_deg": 2}]})",
            "axis is required"},
           {R"({"points": [{"motion": "MOTION_DUAL", "freq_x_hz": 1, "cone_angle_deg": 2}]})",
            "points[0].freq_y_hz"},
           {R"({"points": [{"motion": "MOTION_CLASSICAL", "freq_hz": 1, "cone_angle_deg": 2,
                            "periods": -3}]})",
            "points[0].periods"},
           {R"({"device": "gyro9000", "points": [{"motion": "MOTION_CLASSICAL", "freq_hz": 1,
                "cone_angle_deg": 2}]})",
            "unknown device profile 'gyro9000'"},
           {R"({"replicates": 500, "points": [{"motion": "MOTION_CLASSICAL", "freq_hz": 1,
                "cone_angle_deg": 2}]})",
            "replicates must be in [1, 100]"},
       }) {
    const StatusOr<rig::Campaign> c = PlanJson(k.json);
    ASSERT_FALSE(c.ok()) << k.json;
    EXPECT_NE(c.status().message().find(k.needle), std::string::npos) << c.status().message();
  }
}

TEST(JsonErrors, NameTheLine) {
  v1::CampaignSpec spec;
  const Status syntax = ParseJsonMessage("{\n \"name\": \"x\",\n \"points\": [ 1 2 ]\n}", "f.json", &spec);
  EXPECT_NE(syntax.message().find("f.json: line 3, column"), std::string::npos) << syntax.message();
  const std::string text = "{\n  \"points\": [\n    {\"motion\": \"MOTION_CLASSICAL\",\n     \"freq_hz\": -2,\n     \"cone_angle_deg\": 1}]}";
  ASSERT_TRUE(ParseJsonMessage(text, "f.json", &spec).ok());
  const Status located =
      LocateFieldError(PlanCampaign(spec, DefaultGeometry()).status(), text, "f.json");
  EXPECT_NE(located.message().find("f.json: line 4: points[0].freq_hz"), std::string::npos)
      << located.message();
  const Status unknown = ParseJsonMessage("{\n\"points\": [{\n\"motoin\": 1}]}", "f.json", &spec);
  EXPECT_NE(unknown.message().find("line 3"), std::string::npos) << unknown.message();
  EXPECT_NE(unknown.message().find("motoin"), std::string::npos) << unknown.message();
}

TEST(Presets, ReproduceThePapersExperiments) {
  EXPECT_EQ(PresetCampaign("paper-classical")->points_size(), 40);
  EXPECT_EQ(PresetCampaign("paper-classical")->replicates(), 5);
  EXPECT_EQ(PresetCampaign("paper-attitude")->points_size(), 80);
  EXPECT_EQ(PresetCampaign("paper-dual")->points_size(), 200);
  EXPECT_EQ(PresetCampaign("paper-turntable")->points_size(), 80);
  EXPECT_EQ(PresetCampaign("nope").status().code(), StatusCode::kNotFound);
  for (const std::string& name : PresetNames()) {
    EXPECT_TRUE(PlanCampaign(*PresetCampaign(name), DefaultGeometry()).ok()) << name;
  }
  v1::CampaignSpec spec = *PresetCampaign("paper-classical");
  ASSERT_TRUE(FilterCampaignFrequencies({0.5, 1.0, 2.0}, &spec).ok());
  ASSERT_EQ(spec.points_size(), 3);
  EXPECT_DOUBLE_EQ(spec.points(2).freq_hz(), 2.0);
  EXPECT_FALSE(FilterCampaignFrequencies({0.55}, &spec).ok());
}

}  // namespace
}  // namespace conelab
