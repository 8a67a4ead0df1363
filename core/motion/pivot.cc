#include "core/motion/pivot.h"

namespace conelab {

PoseSample PoseAboutPivot(const RotationSample& rotation, const Eigen::Vector3d& p_home_B,
                          const Eigen::Vector3d& p_PC_P) {
  PoseSample out;
  const Eigen::Vector3d r = rotation.q_WB * p_PC_P;  // p_PC expressed in B
  const Eigen::Vector3d& w = rotation.w_WB_W;
  out.pose.q_BP = rotation.q_WB;
  out.pose.p_BP_B = p_home_B + p_PC_P - r;
  out.w_BP_B = w;
  out.wdot_BP_B = rotation.wdot_WB_W;
  out.v_BP_B = -w.cross(r);
  out.a_BP_B = -(rotation.wdot_WB_W.cross(r) + w.cross(w.cross(r)));
  return out;
}

}  // namespace conelab
