#include "core/kinematics/stewart_geometry.h"
#include "core/common/format.h"

#include <cmath>
#include <string>

#include "core/kinematics/stewart_kinematics.h"
#include "core/math/units.h"

namespace conelab {
namespace {

std::array<Eigen::Vector3d, kLegCount> JointCircle(double radius_m, double first_centre_rad,
                                                   double spacing_rad, bool base) {
  std::array<Eigen::Vector3d, kLegCount> joints;
  for (int pair = 0; pair < 3; ++pair) {
    const double centre = first_centre_rad + pair * DegToRad(120.0);
    // Base pair k = legs (2k, 2k+1) at centre -/+ spacing/2. The platform joint of leg 2k+1 is in
    // the pair at +60 deg, the one of leg 2k+2 in that same pair: so platform pair k (centred at
    // 60 + 120k) holds legs 2k+1 (at centre - spacing/2) and 2k+2 (at centre + spacing/2).
    const double lo = centre - 0.5 * spacing_rad, hi = centre + 0.5 * spacing_rad;
    const int first = base ? 2 * pair : (2 * pair + 1) % kLegCount;
    const int second = base ? 2 * pair + 1 : (2 * pair + 2) % kLegCount;
    joints[static_cast<size_t>(first)] = {radius_m * std::cos(lo), radius_m * std::sin(lo), 0.0};
    joints[static_cast<size_t>(second)] = {radius_m * std::cos(hi), radius_m * std::sin(hi), 0.0};
  }
  return joints;
}


}  // namespace

Pose StewartGeometry::HomePose() const {
  Pose home;
  home.p_BP_B = {0.0, 0.0, home_height_m};
  return home;
}

std::array<Eigen::Vector3d, kLegCount> BaseJointsOf(const SymmetricLayout& layout) {
  return JointCircle(layout.base_radius_m, 0.0, layout.base_joint_spacing_rad, true);
}

std::array<Eigen::Vector3d, kLegCount> PlatformJointsOf(const SymmetricLayout& layout) {
  return JointCircle(layout.platform_radius_m, DegToRad(60.0), layout.platform_joint_spacing_rad,
                     false);
}

StewartGeometry DefaultGeometry() {
  SymmetricLayout layout;
  layout.base_radius_m = 0.50;
  layout.platform_radius_m = 0.30;
  layout.base_joint_spacing_rad = DegToRad(20.0);
  layout.platform_joint_spacing_rad = DegToRad(20.0);
  StewartGeometry g;
  g.p_BA_B = BaseJointsOf(layout);
  g.p_PB_P = PlatformJointsOf(layout);
  g.home_height_m = 0.60;
  g.leg_min_m = 0.55;
  g.leg_max_m = 0.79;
  g.leg_speed_max_m_s = 0.50;
  g.leg_acceleration_max_m_s2 = 20.0;
  return g;
}

namespace {
constexpr double kMaxJointCoordinate_m = 10.0;
}  // namespace

Status ValidateGeometry(const StewartGeometry& g) {
  for (int i = 0; i < kLegCount; ++i) {
    const auto& a = g.p_BA_B[static_cast<size_t>(i)];
    const auto& b = g.p_PB_P[static_cast<size_t>(i)];
    // Physical bounds: a hexapod fits in a 20 m cube; beyond, the numbers are typos or attacks
    // (1e300 limits would overflow the envelope and the kinematics).
    if (!a.allFinite() || a.cwiseAbs().maxCoeff() > kMaxJointCoordinate_m) {
      return InvalidArgument("base_joints_m[" + std::to_string(i) + "] must be finite, within " +
                             FormatNumber(kMaxJointCoordinate_m) + " m of the origin");
    }
    if (!b.allFinite() || b.cwiseAbs().maxCoeff() > kMaxJointCoordinate_m) {
      return InvalidArgument("platform_joints_m[" + std::to_string(i) + "] must be finite, within " +
                             FormatNumber(kMaxJointCoordinate_m) + " m of the origin");
    }
  }
  struct Positive {
    const char* name;
    double value;
    double max;
    const char* unit;
  };
  for (const Positive& p : {Positive{"home_height_m", g.home_height_m, 10.0, "m"},
                            Positive{"leg_min_m", g.leg_min_m, 20.0, "m"},
                            Positive{"leg_max_m", g.leg_max_m, 20.0, "m"},
                            Positive{"leg_speed_max_m_s", g.leg_speed_max_m_s, 10.0, "m/s"},
                            Positive{"leg_acceleration_max_m_s2", g.leg_acceleration_max_m_s2,
                                     1000.0, "m/s^2"}}) {
    if (!(std::isfinite(p.value) && p.value > 0.0 && p.value <= p.max)) {
      return InvalidArgument(std::string(p.name) + " must be in (0, " + FormatNumber(p.max) + "] " +
                             p.unit + ", got " + FormatNumber(p.value));
    }
  }
  if (!(g.leg_max_m > g.leg_min_m)) {
    return InvalidArgument("leg_max_m must be greater than leg_min_m = " + FormatNumber(g.leg_min_m) +
                           " m, got " + FormatNumber(g.leg_max_m));
  }
  const LegVector home_legs = InverseKinematics(g, g.HomePose());
  for (int i = 0; i < kLegCount; ++i) {
    if (home_legs[i] < g.leg_min_m || home_legs[i] > g.leg_max_m) {
      return InvalidArgument("home_height_m = " + FormatNumber(g.home_height_m) + " puts leg " +
                             std::to_string(i + 1) + " at " + FormatNumber(home_legs[i]) +
                             " m, outside the stroke [leg_min_m, leg_max_m] = [" +
                             FormatNumber(g.leg_min_m) + ", " + FormatNumber(g.leg_max_m) + "] m");
    }
  }
  if (IsSingular(g, g.HomePose())) {
    return InvalidArgument(
        "base_joints_m / platform_joints_m: the home pose is singular (the legs cannot hold "
        "the platform); check the joint layout");
  }
  return Status::Ok();
}

}  // namespace conelab
