#include "core/analysis/sine_fit.h"

#include <cmath>

#include <Eigen/Cholesky>

#include "core/math/units.h"

namespace conelab {

SineFitter::SineFitter(double frequency_hz, double window_start_s, double window_end_s)
    : omega_(AngularFrequency(frequency_hz)),
      t_mid_(0.5 * (window_start_s + window_end_s)),
      start_(window_start_s),
      end_(window_end_s) {
  CONELAB_DEMAND(frequency_hz > 0.0 && window_end_s > window_start_s);
}

void SineFitter::Add(double t_s, double y) {
  if (t_s < start_ || t_s > end_) return;
  const Eigen::Vector4d basis(std::sin(omega_ * t_s), std::cos(omega_ * t_s), 1.0, t_s - t_mid_);
  normal_.selfadjointView<Eigen::Lower>().rankUpdate(basis);
  rhs_ += y * basis;
  sum_y2_ += y * y;
  ++count_;
}

StatusOr<SineFit> SineFitter::Solve() const {
  if (count_ < 8) {
    return FailedPrecondition("sine fit needs at least 8 samples in its window, got " +
                              std::to_string(count_));
  }
  const Eigen::Matrix4d A = normal_.selfadjointView<Eigen::Lower>();
  const Eigen::LDLT<Eigen::Matrix4d> ldlt(A);
  if (ldlt.info() != Eigen::Success || !(ldlt.rcond() > 1e-13)) {
    return FailedPrecondition("sine fit is singular: the window is too short for the frequency");
  }
  const Eigen::Vector4d x = ldlt.solve(rhs_);
  SineFit fit;
  fit.amplitude = std::hypot(x[0], x[1]);
  fit.phase_rad = std::atan2(x[1], x[0]);
  fit.offset = x[2];
  fit.drift_per_s = x[3];
  // Residual from the normal equations: |y - Bx|^2 = y'y - 2 x'B'y + x'B'Bx = y'y - x'rhs.
  const double sse = std::max(0.0, sum_y2_ - x.dot(rhs_));
  fit.residual_rms = std::sqrt(sse / count_);
  fit.samples = count_;
  return fit;
}

double WrapAngle(double angle_rad) {
  double a = std::remainder(angle_rad, kTwoPi);  // in [-pi, pi]
  if (a <= -kPi) a += kTwoPi;
  return a;
}

}  // namespace conelab
