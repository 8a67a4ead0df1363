#include "proto/convert/geometry_convert.h"
#include "core/common/format.h"
#include "core/common/fnv.h"

#include <cmath>

#include "core/math/units.h"
#include "proto/convert/json_message.h"

namespace conelab {
namespace {


Eigen::Vector3d FromPoint(const v1::Point3& p) { return {p.x_m(), p.y_m(), p.z_m()}; }

v1::Point3 ToPoint(const Eigen::Vector3d& v) {
  v1::Point3 p;
  p.set_x_m(v.x());
  p.set_y_m(v.y());
  p.set_z_m(v.z());
  return p;
}

Status CheckPositive(const char* field, double value_m) {
  if (std::isfinite(value_m) && value_m > 0.0 && value_m <= 10.0) return Status::Ok();
  return InvalidArgument(std::string(field) + " must be in (0, 10] m, got " +
                         FormatNumber(value_m));
}

Status CheckSpacing(const char* field, double value_deg) {
  if (std::isfinite(value_deg) && value_deg >= 0.0 && value_deg < 120.0) return Status::Ok();
  return InvalidArgument(std::string(field) + " must be in [0, 120) deg, got " + FormatNumber(value_deg));
}

Status CheckJointCount(const char* field, int count) {
  if (count == kLegCount) return Status::Ok();
  return InvalidArgument(std::string(field) + " must list exactly 6 joints, got " +
                         std::to_string(count));
}

}  // namespace

StatusOr<StewartGeometry> GeometryFromProto(const v1::StewartGeometry& m) {
  StewartGeometry g;
  switch (m.layout_case()) {
    case v1::StewartGeometry::kSymmetric: {
      const v1::SymmetricLayout& s = m.symmetric();
      CONELAB_RETURN_IF_ERROR(CheckPositive("symmetric.base_radius_m", s.base_radius_m()));
      CONELAB_RETURN_IF_ERROR(
          CheckPositive("symmetric.platform_radius_m", s.platform_radius_m()));
      CONELAB_RETURN_IF_ERROR(
          CheckSpacing("symmetric.base_joint_spacing_deg", s.base_joint_spacing_deg()));
      CONELAB_RETURN_IF_ERROR(
          CheckSpacing("symmetric.platform_joint_spacing_deg", s.platform_joint_spacing_deg()));
      SymmetricLayout layout;
      layout.base_radius_m = s.base_radius_m();
      layout.platform_radius_m = s.platform_radius_m();
      layout.base_joint_spacing_rad = DegToRad(s.base_joint_spacing_deg());
      layout.platform_joint_spacing_rad = DegToRad(s.platform_joint_spacing_deg());
      g.p_BA_B = BaseJointsOf(layout);
      g.p_PB_P = PlatformJointsOf(layout);
      break;
    }
    case v1::StewartGeometry::kJoints: {
      const v1::JointLayout& j = m.joints();
      CONELAB_RETURN_IF_ERROR(CheckJointCount("joints.base_joints_m", j.base_joints_m_size()));
      CONELAB_RETURN_IF_ERROR(
          CheckJointCount("joints.platform_joints_m", j.platform_joints_m_size()));
      for (int i = 0; i < kLegCount; ++i) {
        g.p_BA_B[static_cast<size_t>(i)] = FromPoint(j.base_joints_m(i));
        g.p_PB_P[static_cast<size_t>(i)] = FromPoint(j.platform_joints_m(i));
      }
      break;
    }
    case v1::StewartGeometry::LAYOUT_NOT_SET:
      return InvalidArgument("geometry needs a layout: either \"symmetric\" or \"joints\"");
  }
  g.home_height_m = m.home_height_m();
  g.leg_min_m = m.leg_min_m();
  g.leg_max_m = m.leg_max_m();
  g.leg_speed_max_m_s = m.leg_speed_max_m_s();
  g.leg_acceleration_max_m_s2 = m.leg_acceleration_max_m_s2();
  CONELAB_RETURN_IF_ERROR(ValidateGeometry(g));
  return g;
}

v1::StewartGeometry GeometryToProto(const StewartGeometry& g, const std::string& name) {
  v1::StewartGeometry m;
  m.set_name(name);
  v1::JointLayout* joints = m.mutable_joints();
  for (size_t i = 0; i < kLegCount; ++i) {
    *joints->add_base_joints_m() = ToPoint(g.p_BA_B[i]);
    *joints->add_platform_joints_m() = ToPoint(g.p_PB_P[i]);
  }
  m.set_home_height_m(g.home_height_m);
  m.set_leg_min_m(g.leg_min_m);
  m.set_leg_max_m(g.leg_max_m);
  m.set_leg_speed_max_m_s(g.leg_speed_max_m_s);
  m.set_leg_acceleration_max_m_s2(g.leg_acceleration_max_m_s2);
  return m;
}

StatusOr<StewartGeometry> LoadGeometryFile(const std::string& path) {
  v1::StewartGeometry message;
  CONELAB_RETURN_IF_ERROR(ReadJsonMessageFile(path, &message));
  StatusOr<StewartGeometry> geometry = GeometryFromProto(message);
  if (!geometry.ok()) return geometry.status().WithPrefix(path);
  return geometry;
}

std::string GeometryDigest(const v1::StewartGeometry& geometry) {
  return Fnv1a64Hex(geometry.SerializeAsString());
}

}  // namespace conelab
