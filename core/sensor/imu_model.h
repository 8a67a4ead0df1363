// The inertial sensors of a MEMS inclinometer: a tri-axis accelerometer and a tri-axis gyroscope,
// each with the error model of a MEMS triad (IEEE Std 1293 / 952 vocabulary):
//
//   y = Q( sat( LPF( (I + M) (I + diag(s +- d/2)) x' + b0 + b(t) + n ) ) )   sampled at
//                                                                           sample_rate_hz
//   x' = x + G f for the gyro (its input as the sensing element sees it), x for the accelerometer
//   x     the true input in the sensor frame S: specific force [m/s^2] or angular rate [rad/s]
//   s     scale-factor errors (fractional), M misalignment / cross-coupling (off-diagonal, rad)
//   d     scale-factor asymmetry (IEEE Std 952): the positive inputs' scale factor minus the
//         negative inputs', fractional (+ d/2 for x' > 0, - d/2 for x' < 0)
//   G f   the gyro's g-sensitivity: a rate error of G [rad/s per m/s^2] times the specific force
//         (gyro only)
//   b0    turn-on bias; b(t) bias instability as a first-order Gauss-Markov process
//   n     white noise of density N [unit/sqrt(Hz)] (velocity / angle random walk)
//   LPF   the sensor's bandwidth: a 2nd-order Butterworth low-pass at bandwidth_hz (0: none)
//   sat   range saturation at +-range;  Q quantization to one LSB (0: none)
//
// The model is stepped at the physics rate (input_rate_hz, e.g. the 1 kHz servo cycle) where the
// low-pass and the noise act, and decimated to the sensor's sample rate. Deterministic for a seed.
// Not thread-safe.
#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "core/common/status.h"
#include "core/fusion/imu_sample.h"
#include "core/math/filters.h"
#include "core/math/random.h"

namespace conelab {

struct TriadErrorModel {
  Eigen::Vector3d bias = Eigen::Vector3d::Zero();
  double bias_instability = 0.0;      // 1-sigma of the Gauss-Markov bias [unit]
  double bias_correlation_s = 100.0;  // its correlation time
  double noise_density = 0.0;         // [unit / sqrt(Hz)]
  Eigen::Vector3d scale_factor_error = Eigen::Vector3d::Zero();
  Eigen::Vector3d scale_factor_asymmetry = Eigen::Vector3d::Zero();  // fractional, per axis
  Eigen::Matrix3d misalignment = Eigen::Matrix3d::Zero();  // off-diagonal cross-coupling
  double quantization = 0.0;          // one LSB [unit]; 0 = none
  double range = 1e300;               // saturation [unit]
  double bandwidth_hz = 0.0;          // 2nd-order low-pass corner; 0 = none
  // Per-axis sample delay [s], >= 0: the age of each axis's value when the triad's sample is
  // stamped (a multiplexed read-out or a longer filter chain on one axis). Rounded to the physics
  // step.
  Eigen::Vector3d axis_delay_s = Eigen::Vector3d::Zero();
};

struct ImuParams {
  TriadErrorModel accel;  // m/s^2
  TriadErrorModel gyro;   // rad/s
  // The gyro's g-sensitivity [rad/s per m/s^2]: its rate error per unit of specific force.
  Eigen::Matrix3d gyro_g_sensitivity = Eigen::Matrix3d::Zero();
  double sample_rate_hz = 200.0;
};

Status ValidateImu(const ImuParams& params, double input_rate_hz);

class ImuModel {
 public:
  // Requires ValidateImu(params, input_rate_hz).ok(); sample_rate_hz must divide input_rate_hz.
  ImuModel(const ImuParams& params, double input_rate_hz, uint64_t seed);

  // One physics step at time t_s with the true specific force and angular rate in S. Returns true
  // and fills `out` when a sensor sample is due.
  bool Step(double t_s, const Eigen::Vector3d& specific_force_S, const Eigen::Vector3d& rate_S,
            ImuSample* out);

  const ImuParams& params() const { return params_; }

 private:
  struct Triad {
    TriadErrorModel model;
    Eigen::Matrix3d misalign;  // I + M
    Eigen::Vector3d scale_positive, scale_negative;  // 1 + s +- d/2
    Eigen::Vector3d bias_walk = Eigen::Vector3d::Zero();
    double walk_decay = 1.0, walk_sigma = 0.0, noise_sigma = 0.0;
    Biquad<3> lowpass;
    bool filtered = false;
    Eigen::Vector3d current = Eigen::Vector3d::Zero();
    // Delay line of the filtered values at the physics rate (only when an axis is delayed).
    std::vector<Eigen::Vector3d> history;
    size_t head = 0;
    bool primed = false;
    Eigen::Vector3i delay_steps = Eigen::Vector3i::Zero();
    void Init(const TriadErrorModel& m, double input_rate_hz, double sample_rate_hz);
    // One physics step: the new filtered value (current) and, with delays, the delay line.
    void Step(const Eigen::Vector3d& x, Rng* rng);
    // The value each axis reports now (its delay applied).
    Eigen::Vector3d Delayed() const;
    void Walk(Rng* rng);
    Eigen::Vector3d Finish(const Eigen::Vector3d& y) const;
  };

  ImuParams params_;
  Triad accel_, gyro_;
  Rng rng_;
  int decimation_ = 1;
  int counter_ = 0;
};

}  // namespace conelab
