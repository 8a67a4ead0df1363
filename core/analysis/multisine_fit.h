// Least-squares fit of one or two signals sampled at the same instants to sinusoids at known
// frequencies, an offset and a linear drift (IEEE Std 1057's sine fit, generalised):
//
//   y_c(t) ~ sum_k [a_ck sin(w_k t) + b_ck cos(w_k t)] + c_c + d_c (t - t_mid)
//
// The frequencies are every component the motion puts into the signal: the axis frequencies and
// the low harmonics and intermodulation products a sensor's nonlinearity or cross-coupling makes
// of them (MotionComponents). Fitting them all keeps a sinusoid the motion contains out of the
// offset and the drift: over a window that is not a whole number of its periods, a sinusoid the
// fit leaves out leaks into the slope.
//
// Each estimate carries a standard uncertainty identified from the data themselves:
// - offset and drift: the fit's covariance under a noise model of the residuals, white noise plus
//   a random walk, their strengths from the Allan variance of the residuals' block means (IEEE
//   Std 952's method). A fusion filter's tilt error is a random walk over windows shorter than
//   its time constant: the white-noise formula sigma^2 (B'B)^-1 would understate the drift's
//   uncertainty by orders of magnitude there. For residuals correlated over less than the window
//   the random-walk term overstates it (a conservative budget).
// - a sinusoid's amplitude and phase: the noise next to its frequency, measured by probes —
//   sinusoids at f -+ 2/T and f -+ 3/T fitted with the rest, whose true amplitude is zero, so that
//   their fitted coefficients are samples of the noise the estimate at f sees (a low-pass in the
//   device shapes that noise: a model extrapolated from low frequencies would not). Each pair's
//   sidebands, rotated into the carrier's phase, split into amplitude noise (u = conj l) and
//   phase noise (u = -conj l): the two differ when the noise is the carrier's own modulation (a
//   filter's tilt error on a cone). Without probes, the noise model's covariance.
// docs/analysis.md gives the figures.
//
// The normal equations are accumulated one sample at a time (no sample buffer), with time measured
// from the window's middle for conditioning; memory is fixed (256 block sums). Units are the
// caller's; frequencies in hertz. Not thread-safe.
#pragma once

#include <complex>
#include <limits>
#include <vector>

#include <Eigen/Core>

#include "core/common/status.h"

namespace conelab {

// The frequencies a motion puts into a tilt signal, for a window of `window_s`: the axis
// frequencies first, in the order given, then their 2nd and 3rd harmonics and the intermodulation
// products |m f1 +- n f2| (m + n <= 3). A frequency closer than 1 / window_s to zero or to one
// already in the set is left out: over the window the fit cannot tell it from the drift or from
// that one.
std::vector<double> MotionComponents(const std::vector<double>& axis_frequencies_hz,
                                     double window_s);

// One sinusoid of one channel.
struct SineEstimate {
  double amplitude = 0.0;
  double phase_rad = 0.0;  // y = amplitude sin(w t + phase) + ..., in (-pi, pi]
  double amplitude_u = 0.0;
  double phase_u_rad = 0.0;
  // The degrees of freedom of those uncertainties: two per probe pair (each pair's amplitude and
  // phase noise is a 2-vector); infinity when they come from the noise model's covariance.
  double noise_dof = std::numeric_limits<double>::infinity();
};

// One channel's fit.
struct ChannelEstimate {
  std::vector<SineEstimate> sines;  // one per frequency fitted, in the order given
  double offset = 0.0;              // at the window's middle
  double drift_per_s = 0.0;
  double offset_u = 0.0;
  double drift_u_per_s = 0.0;
  double residual_rms = 0.0;
  // The residuals' noise model: white noise of one-sided density [unit/sqrt(Hz)] and the random
  // walk's diffusion [unit^2/s].
  double white_density = 0.0;
  double walk_diffusion = 0.0;
};

struct MultiSineFit {
  std::vector<ChannelEstimate> channels;
  int samples = 0;
  // How many of the frequencies given were fitted. An optional component is dropped when the
  // window cannot tell it from the drift or the required sinusoids — when with it their variance
  // would be more than 4 times what it is without the optional ones (a few low-frequency
  // intermodulation products over a short window mimic a line), or the model would be singular
  // (a component above the samples' Nyquist frequency aliasing onto another). Never fewer than
  // `required`.
  int frequencies_fitted = 0;
};

class MultiSineFitter {
 public:
  static constexpr int kMaxFrequencies = 12;
  static constexpr int kProbesPerFrequency = 4;
  static constexpr int kMaxChannels = 2;

  // Fits over [window_start_s, window_end_s]. `frequencies_hz` (each > 0, at most
  // kMaxFrequencies): the first `required` ones must be fitted (Solve fails otherwise), the rest may
  // be dropped. 1 <= channels <= kMaxChannels. `probes`: the required frequencies' amplitude and
  // phase uncertainties from probes next to them (above).
  MultiSineFitter(const std::vector<double>& frequencies_hz, int required, int channels,
                  double window_start_s, double window_end_s, bool probes = false);

  // Adds one sample of every channel (y has `channels` values); samples outside the window are
  // ignored. A sample with a non-finite time or value anywhere makes Solve fail.
  void Add(double t_s, const double* y);

  // FAILED_PRECONDITION with a non-finite sample, fewer than 8 samples, or when even the required
  // model is singular (the window too short for the frequencies).
  StatusOr<MultiSineFit> Solve() const;

 private:
  static constexpr int kMaxParams = 2 * (kMaxFrequencies + 2 * kProbesPerFrequency) + 2;
  static constexpr int kBlocks = 256;
  using Matrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxParams, kMaxParams>;
  using Vector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxParams, 1>;
  using ChannelMatrix =
      Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxParams, kMaxChannels>;

  int params() const { return 2 * static_cast<int>(omega_.size()) + 2; }
  void Basis(double t_s, Vector* basis);
  // The noise at required frequency j from its probe pairs among the `active` frequencies of the
  // solution x: the variance of its amplitude and of amplitude x phase (the sidebands split into
  // amplitude and phase noise). False without two pairs.
  bool ProbeNoise(int j, const std::vector<bool>& active, const Eigen::VectorXd& x,
                  double* amplitude_var, double* phase_var, int* pairs_used) const;
  // The inverse of the normal matrix restricted to offset, drift and the `active` frequencies, in
  // the full parameter space (zero elsewhere); false when singular.
  bool InverseOf(const Eigen::MatrixXd& full, const std::vector<bool>& active,
                 Eigen::MatrixXd* inverse) const;
  // The components to fit (see the .cc) and the normal matrix's inverse with them; false when
  // even the required ones are singular.
  bool SelectComponents(const Eigen::MatrixXd& full, std::vector<bool>* active,
                        Eigen::MatrixXd* inverse) const;

  std::vector<double> frequencies_hz_, omega_;
  int required_;
  int components_;  // frequencies given; the probes follow them in omega_
  // probe_of_[j]: the indices in omega_ of the probes of required frequency j.
  std::vector<std::vector<int>> probe_of_;
  int channels_;
  double start_, end_, t_mid_, half_width_;
  Matrix normal_;
  ChannelMatrix rhs_;
  Eigen::Vector2d sum_y2_ = Eigen::Vector2d::Zero();
  // The basis's phasors e^{i w t} at the last sample and the rotation of the last step.
  // Every 64 samples: the coherent error of a step known to 1 ulp stays below 1e-12 rad.
  static constexpr int kReseed = 64;
  std::vector<std::complex<double>> phasor_, rotation_;
  double last_t_s_ = -1e300, step_s_ = 0.0;
  int since_exact_ = 0;
  int count_ = 0;
  int non_finite_ = 0;
  // Per block of the window: sample count, the basis summed, each channel summed.
  Eigen::VectorXi block_count_;
  Eigen::MatrixXd block_basis_;  // params x kBlocks
  Eigen::MatrixXd block_y_;      // channels x kBlocks
};

}  // namespace conelab
