// The frames of conelab, defined once (notation after Drake's monogram notation).
//
//   W  world: z_W up, gravity is -g z_W. The base frame B of the Stewart platform coincides with W
//      (the base is bolted to the lab floor), so X_WB = identity and we write B for both where
//      the kinematics is concerned.
//   B  base: origin at the centre of the base joint circle, base joints in the plane z_B = 0.
//   P  platform (moving top plate): origin at the centre of the platform joint circle, platform
//      joints in the plane z_P = 0; at the home pose P is B translated by home_height along z_B.
//   S  sensor (the inclinometer's case): mounted on P at p_PS with orientation R_PS (the mount
//      deflection of the attitude cone).
//
// Names carry their frames: R_BP is the orientation of P in B (it maps vectors expressed in P to
// vectors expressed in B), p_BP_B the position of P's origin from B's origin, expressed in B,
// w_BP_B the angular velocity of P relative to B, expressed in B. Quaternions are stored as
// Eigen::Quaterniond (Hamilton product, active rotation body -> world); on every edge they are
// written [w, x, y, z].
//
// Euler angles are roll-pitch-yaw in the ZYX convention: R = Rz(yaw) * Ry(pitch) * Rx(roll),
// roll = atan2(R32, R33), pitch = -asin(R31), yaw = atan2(R21, R11). The tilt reported by an
// inclinometer is this roll and pitch of its sensor frame.
#pragma once
