// Least-squares sine fit at a known frequency (IEEE Std 1057 three-parameter fit) extended with a
// linear drift term:
//
//   y(t) ~ a sin(w t) + b cos(w t) + c + d (t - t_mid)
//
// amplitude = hypot(a, b), phase = atan2(b, a) (y = amplitude sin(w t + phase) + ...), offset c
// at the window's middle, drift d per second: MultiSineFitter (core/analysis/multisine_fit.h)
// with one frequency and one channel, for callers that want just that.
//
// Units are the caller's (radians in, radians out); frequency in hertz. Not thread-safe.
#pragma once

#include "core/analysis/multisine_fit.h"
#include "core/common/status.h"

namespace conelab {

struct SineFit {
  double amplitude = 0.0;
  double phase_rad = 0.0;   // of the sine, in (-pi, pi]
  double offset = 0.0;      // at the window's middle
  double drift_per_s = 0.0;
  double residual_rms = 0.0;
  int samples = 0;
};

class SineFitter {
 public:
  // Fits over [window_start_s, window_end_s] at frequency_hz. Requires frequency_hz > 0 and a
  // non-empty window.
  SineFitter(double frequency_hz, double window_start_s, double window_end_s);

  // Adds one sample; samples outside the window are ignored.
  void Add(double t_s, double y);

  // The fit; FAILED_PRECONDITION with fewer than 8 samples or a singular system (the window too
  // short for the frequency).
  StatusOr<SineFit> Solve() const;

 private:
  MultiSineFitter fitter_;
};

// Wraps an angle to (-pi, pi].
double WrapAngle(double angle_rad);

}  // namespace conelab
