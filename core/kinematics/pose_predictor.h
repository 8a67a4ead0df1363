// A warm start for forward kinematics in a servo loop: the next pose extrapolated from the last
// three by a quadratic in time, for the position and for the quaternion's components
// (renormalised; the components are smooth functions of time on one hemisphere). On a smooth
// trajectory sampled at 1 kHz the prediction is within ~1e-7 m of the solution, so one Newton
// step converges. Allocation-free; not thread-safe.
#pragma once

#include "core/math/pose.h"

namespace conelab {

class PosePredictor {
 public:
  explicit PosePredictor(const Pose& initial) { Reset(initial); }

  // All history at `pose` (at rest).
  void Reset(const Pose& pose) { h_[0] = h_[1] = h_[2] = pose; }

  void Push(const Pose& pose) {
    h_[0] = h_[1];
    h_[1] = h_[2];
    h_[2] = pose;
  }

  Pose Predict() const {
    Pose p;
    p.p_BP_B = 3.0 * h_[2].p_BP_B - 3.0 * h_[1].p_BP_B + h_[0].p_BP_B;
    // Align the older quaternions with the newest (q and -q are the same rotation).
    const double s1 = h_[1].q_BP.dot(h_[2].q_BP) < 0.0 ? -1.0 : 1.0;
    const double s0 = h_[0].q_BP.dot(h_[2].q_BP) < 0.0 ? -1.0 : 1.0;
    p.q_BP.coeffs() = 3.0 * h_[2].q_BP.coeffs() - 3.0 * s1 * h_[1].q_BP.coeffs() +
                      s0 * h_[0].q_BP.coeffs();
    p.q_BP.normalize();
    return p;
  }

  const Pose& last() const { return h_[2]; }

 private:
  Pose h_[3];
};

}  // namespace conelab
