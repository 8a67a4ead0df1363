#include "core/analysis/sine_fit.h"

#include <cmath>

#include "core/math/units.h"

namespace conelab {

SineFitter::SineFitter(double frequency_hz, double window_start_s, double window_end_s)
    : fitter_({frequency_hz}, 1, 1, window_start_s, window_end_s) {}

void SineFitter::Add(double t_s, double y) { fitter_.Add(t_s, &y); }

StatusOr<SineFit> SineFitter::Solve() const {
  const StatusOr<MultiSineFit> solved = fitter_.Solve();
  if (!solved.ok()) return solved.status();
  const ChannelEstimate& c = solved->channels[0];
  SineFit fit;
  fit.amplitude = c.sines[0].amplitude;
  fit.phase_rad = c.sines[0].phase_rad;
  fit.offset = c.offset;
  fit.drift_per_s = c.drift_per_s;
  fit.residual_rms = c.residual_rms;
  fit.samples = solved->samples;
  return fit;
}

double WrapAngle(double angle_rad) {
  double a = std::remainder(angle_rad, kTwoPi);  // in [-pi, pi]
  if (a <= -kPi) a += kTwoPi;
  return a;
}

}  // namespace conelab
