// Identification of a device's frequency response from its measured sensitivity S(f) and phase
// φ(f): a weighted least-squares fit (Levenberg–Marquardt) of a low-order model with a pure delay,
//
//   order 1:  H(s) = K e^{-s τ} / (1 + s / ω_c)
//   order 2:  H(s) = K e^{-s τ} ω_n² / (s² + 2 ζ ω_n s + ω_n²)
//
// K the DC gain (a device's scale-factor error: without it, a gain offset would move the corner)
//
// to 20 lg|H| and arg H, each residual divided by its standard uncertainty. The parameters'
// covariance is (JᵀJ)⁻¹, scaled by the Birge ratio χ²/dof when the residuals exceed their stated
// uncertainties (the model or the uncertainties are then not the whole story, and the fit says
// so; the Birge ratio reported is √(χ²/dof)). The −3 dB bandwidth (below K): ω_c; or
// ω_n √(1 − 2ζ² + √((1 − 2ζ²)² + 1)). The uncertainties do not include the model's own error
// (a response that is not exactly of the order fitted).
//
// Pure; units SI (hertz, radians, seconds).
#pragma once

#include <vector>

#include "core/common/status.h"

namespace conelab {

struct ResponsePoint {
  double frequency_hz = 0.0;
  double gain_db = 0.0;
  double gain_u_db = 0.0;    // standard uncertainty; a floor of 1e-6 dB applies
  double phase_rad = 0.0;    // in (-pi, pi]: unwrapped along frequency here
  double phase_u_rad = 0.0;  // a floor of 1e-7 rad applies
};

struct ResponseModel {
  int order = 1;
  double bandwidth_hz = 0.0, bandwidth_u_hz = 0.0;  // -3 dB
  double natural_hz = 0.0, natural_u_hz = 0.0;      // order 2 (order 1: the corner)
  double damping = 0.0, damping_u = 0.0;            // order 2 only
  double delay_s = 0.0, delay_u_s = 0.0;
  double dc_gain_db = 0.0, dc_gain_u_db = 0.0;
  double chi2 = 0.0;
  int dof = 0;
  double birge_ratio = 1.0;  // sqrt(chi2 / dof)
};

// order 1 or 2, or 0: both are fitted and the second order is taken when it explains the data
// significantly better (its chi-square drop is more than 10 times its residual variance per
// degree of freedom: an F test, p < 1 % from 15 degrees of freedom on) with a damping in (0, 5).
// INVALID_ARGUMENT for fewer distinct frequencies than the model needs, a frequency that is not
// positive and finite, a non-finite value or a negative uncertainty; FAILED_PRECONDITION when the
// fit does not converge (a second order on a first-order response), or the corner is not
// determined (above twice the highest frequency measured).
StatusOr<ResponseModel> IdentifyResponse(const std::vector<ResponsePoint>& points, int order = 0);

}  // namespace conelab
