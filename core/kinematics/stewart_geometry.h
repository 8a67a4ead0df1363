// StewartGeometry: the immutable model of a 6-6 Stewart platform (after Pinocchio's Model/Data
// split: this is the model; per-loop scratch lives with the solvers' callers).
//
// Leg i joins base joint a_i (p_BA_B[i], in the base frame, z = 0) to platform joint b_i
// (p_PB_P[i], in the platform frame, z = 0). Its length is L_i = | p_BP_B + R_BP b_i - a_i |.
// At the home pose the platform is level and its origin is home_height_m above the base origin.
// Each leg is limited in stroke [leg_min_m, leg_max_m], speed and acceleration.
//
// Units: metres, seconds, radians. Value type; thread-safe to share once built.
#pragma once

#include <array>

#include <Eigen/Core>

#include "core/common/status.h"
#include "core/math/pose.h"

namespace conelab {

inline constexpr int kLegCount = 6;
using LegVector = Eigen::Matrix<double, kLegCount, 1>;

struct StewartGeometry {
  std::array<Eigen::Vector3d, kLegCount> p_BA_B;  // base joints a_i, in B
  std::array<Eigen::Vector3d, kLegCount> p_PB_P;  // platform joints b_i, in P
  double home_height_m = 0.0;
  double leg_min_m = 0.0;
  double leg_max_m = 0.0;
  double leg_speed_max_m_s = 0.0;
  double leg_acceleration_max_m_s2 = 0.0;

  // The home pose: level, origin at (0, 0, home_height_m).
  Pose HomePose() const;
};

// A symmetric 6-6 layout: joints in three pairs on a base circle and a platform circle. Each pair
// is centred at 0, 120 and 240 deg on the base and at 60, 180 and 300 deg on the platform; the two
// joints of a pair are joint_spacing apart (angle at the circle's centre). Leg i joins each base
// joint to the nearer joint of the neighbouring platform pair — the usual zig-zag.
struct SymmetricLayout {
  double base_radius_m = 0.0;
  double platform_radius_m = 0.0;
  double base_joint_spacing_rad = 0.0;      // [0, 120 deg)
  double platform_joint_spacing_rad = 0.0;  // [0, 120 deg)
};

std::array<Eigen::Vector3d, kLegCount> BaseJointsOf(const SymmetricLayout& layout);
std::array<Eigen::Vector3d, kLegCount> PlatformJointsOf(const SymmetricLayout& layout);

// The built-in geometry: a mid-size laboratory hexapod (base circle 0.50 m, top plate 0.30 m,
// 0.24 m of stroke) able to draw the paper's 10 deg cones at low frequency and smaller cones up
// to 4 Hz. docs/kinematics.md gives its numbers and envelope.
StewartGeometry DefaultGeometry();

// OK when the geometry is usable: every number finite, limits positive, 0 < leg_min < leg_max,
// the home pose inside the stroke and not singular. Otherwise INVALID_ARGUMENT naming the field
// (by its file name, e.g. "leg_max_m") with the value and the allowed range.
Status ValidateGeometry(const StewartGeometry& geometry);

}  // namespace conelab
