#include "proto/convert/geometry_convert.h"

#include <cstdio>
#include <fstream>

#include <gtest/gtest.h>

#include "proto/convert/json_message.h"

namespace conelab {
namespace {

std::string WriteTemp(const std::string& name, const std::string& text) {
  const std::string path = ::testing::TempDir() + name;
  std::ofstream(path) << text;
  return path;
}

void ExpectSameGeometry(const StewartGeometry& a, const StewartGeometry& b, double tol) {
  for (size_t i = 0; i < kLegCount; ++i) {
    EXPECT_LE((a.p_BA_B[i] - b.p_BA_B[i]).norm(), tol);
    EXPECT_LE((a.p_PB_P[i] - b.p_PB_P[i]).norm(), tol);
  }
  EXPECT_EQ(a.home_height_m, b.home_height_m);
  EXPECT_EQ(a.leg_min_m, b.leg_min_m);
  EXPECT_EQ(a.leg_max_m, b.leg_max_m);
  EXPECT_EQ(a.leg_speed_max_m_s, b.leg_speed_max_m_s);
  EXPECT_EQ(a.leg_acceleration_max_m_s2, b.leg_acceleration_max_m_s2);
}

TEST(GeometryFile, TheShippedDefaultFileIsTheBuiltInGeometry) {
  const StatusOr<StewartGeometry> g =
      LoadGeometryFile(std::string(CONELAB_SOURCE_DIR) + "/deploy/geometry-default.json");
  ASSERT_TRUE(g.ok()) << g.status().ToString();
  ExpectSameGeometry(*g, DefaultGeometry(), 1e-15);
}

TEST(GeometryProto, RoundTripsThroughTheExplicitJointForm) {
  const StewartGeometry g = DefaultGeometry();
  const v1::StewartGeometry m = GeometryToProto(g, "x");
  // Through JSON text as well: what a file holds.
  v1::StewartGeometry parsed;
  ASSERT_TRUE(ParseJsonMessage(MessageToJson(m), "test", &parsed).ok());
  const StatusOr<StewartGeometry> back = GeometryFromProto(parsed);
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  ExpectSameGeometry(*back, g, 0.0);
}

TEST(GeometryFile, ErrorsNameTheFileAndTheField) {
  const StatusOr<StewartGeometry> missing = LoadGeometryFile("/nonexistent/geometry.json");
  EXPECT_EQ(missing.status().code(), StatusCode::kNotFound);

  const std::string bad_json = WriteTemp("bad.json", "{\"home_height_m\": 0.6,");
  const StatusOr<StewartGeometry> malformed = LoadGeometryFile(bad_json);
  EXPECT_EQ(malformed.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(malformed.status().message().find(bad_json), std::string::npos);

  const std::string unknown = WriteTemp("unknown.json", "{\"home_hieght_m\": 0.6}");
  EXPECT_NE(LoadGeometryFile(unknown).status().message().find("home_hieght_m"), std::string::npos);

  const std::string no_layout = WriteTemp("nolayout.json", "{\"home_height_m\": 0.6}");
  EXPECT_NE(LoadGeometryFile(no_layout).status().message().find("layout"), std::string::npos);

  const std::string negative = WriteTemp(
      "negative.json",
      "{\"symmetric\": {\"base_radius_m\": -0.5, \"platform_radius_m\": 0.3}, "
      "\"home_height_m\": 0.6, \"leg_min_m\": 0.5, \"leg_max_m\": 0.8, "
      "\"leg_speed_max_m_s\": 0.5, \"leg_acceleration_max_m_s2\": 20}");
  const std::string message = LoadGeometryFile(negative).status().message();
  EXPECT_NE(message.find("symmetric.base_radius_m"), std::string::npos) << message;
  EXPECT_NE(message.find("-0.5"), std::string::npos) << message;

  // Limits beyond any hexapod (typos, or 1e300 that would overflow the envelope) are refused.
  for (const char* field : {"leg_max_m", "leg_speed_max_m_s", "leg_acceleration_max_m_s2",
                            "home_height_m"}) {
    v1::StewartGeometry huge = GeometryToProto(DefaultGeometry(), "huge");
    const google::protobuf::FieldDescriptor* f = huge.GetDescriptor()->FindFieldByName(field);
    ASSERT_NE(f, nullptr) << field;
    huge.GetReflection()->SetDouble(&huge, f, 1e300);
    const std::string refused = GeometryFromProto(huge).status().message();
    EXPECT_NE(refused.find(std::string(field) + " must be in (0, "), std::string::npos) << refused;
  }
  v1::StewartGeometry far = GeometryToProto(DefaultGeometry(), "far");
  far.mutable_joints()->mutable_base_joints_m(2)->set_x_m(1e300);
  EXPECT_NE(GeometryFromProto(far).status().message().find("base_joints_m[2]"), std::string::npos);

  v1::StewartGeometry five = GeometryToProto(DefaultGeometry(), "five");
  five.mutable_joints()->mutable_base_joints_m()->RemoveLast();
  EXPECT_NE(GeometryFromProto(five).status().message().find("exactly 6"), std::string::npos);
}

}  // namespace
}  // namespace conelab
