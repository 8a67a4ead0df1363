#include "core/sensor/imu_model.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "core/common/format.h"

namespace conelab {
namespace {

constexpr double kMaxAxisDelay_s = 0.1;

Status CheckTriad(const char* name, const TriadErrorModel& m, double input_rate_hz) {
  const std::string prefix(name);
  if (!m.bias.allFinite() || !m.scale_factor_error.allFinite() || !m.misalignment.allFinite()) {
    return InvalidArgument(prefix + ": bias, scale factor and misalignment must be finite");
  }
  if (!m.scale_factor_asymmetry.allFinite() || m.scale_factor_asymmetry.cwiseAbs().maxCoeff() > 0.1) {
    return InvalidArgument(prefix + ".scale_factor_asymmetry must be in [-0.1, 0.1] per axis");
  }
  for (const auto& [field, value] :
       {std::pair{"bias_instability", m.bias_instability},
        std::pair{"noise_density", m.noise_density}, std::pair{"quantization", m.quantization},
        std::pair{"bandwidth_hz", m.bandwidth_hz}}) {
    if (!(std::isfinite(value) && value >= 0.0)) {
      return InvalidArgument(prefix + "." + field + " must be a finite number >= 0, got " +
                             FormatNumber(value));
    }
  }
  if (!(m.bias_correlation_s > 0.0)) {
    return InvalidArgument(prefix + ".bias_correlation_s must be > 0");
  }
  if (!(m.range > 0.0)) return InvalidArgument(prefix + ".range must be > 0");
  if (!m.axis_delay_s.allFinite() || m.axis_delay_s.minCoeff() < 0.0 ||
      m.axis_delay_s.maxCoeff() > kMaxAxisDelay_s) {
    return InvalidArgument(prefix + ".axis_delay_s must be in [0, " +
                           FormatNumber(kMaxAxisDelay_s) + "] s");
  }
  if (m.bandwidth_hz >= 0.5 * input_rate_hz) {
    return InvalidArgument(prefix + ".bandwidth_hz must be below half the physics rate (" +
                           FormatNumber(0.5 * input_rate_hz) + " Hz), got " +
                           FormatNumber(m.bandwidth_hz));
  }
  return Status::Ok();
}

}  // namespace

Status ValidateImu(const ImuParams& p, double input_rate_hz) {
  if (!p.gyro_g_sensitivity.allFinite() || p.gyro_g_sensitivity.cwiseAbs().maxCoeff() > 1e-2) {
    return InvalidArgument("gyro_g_sensitivity must be finite, each entry in [-0.01, 0.01] rad/s "
                           "per m/s^2");
  }
  CONELAB_RETURN_IF_ERROR(CheckTriad("accel", p.accel, input_rate_hz));
  CONELAB_RETURN_IF_ERROR(CheckTriad("gyro", p.gyro, input_rate_hz));
  const double ratio = input_rate_hz / p.sample_rate_hz;
  if (!(p.sample_rate_hz > 0.0) || std::fabs(ratio - std::round(ratio)) > 1e-9 || ratio < 1.0) {
    return InvalidArgument("imu sample_rate_hz must divide the physics rate " +
                           FormatNumber(input_rate_hz) + " Hz, got " +
                           FormatNumber(p.sample_rate_hz));
  }
  return Status::Ok();
}

void ImuModel::Triad::Init(const TriadErrorModel& m, double input_rate_hz, double sample_rate_hz) {
  model = m;
  Eigen::Matrix3d M = m.misalignment;
  M.diagonal().setZero();
  misalign = Eigen::Matrix3d::Identity() + M;
  scale_positive = Eigen::Vector3d::Ones() + m.scale_factor_error + 0.5 * m.scale_factor_asymmetry;
  scale_negative = Eigen::Vector3d::Ones() + m.scale_factor_error - 0.5 * m.scale_factor_asymmetry;
  // The bias instability evolves over hundreds of seconds: it is stepped at the sample rate
  // (see Walk), the white noise at the physics rate, before the sensor's low-pass.
  const double dt = 1.0 / sample_rate_hz;
  walk_decay = std::exp(-dt / m.bias_correlation_s);
  walk_sigma = m.bias_instability * std::sqrt(1.0 - walk_decay * walk_decay);
  // White noise of one-sided density N sampled at fs: variance N^2 fs / 2.
  noise_sigma = m.noise_density * std::sqrt(0.5 * input_rate_hz);
  filtered = m.bandwidth_hz > 0.0;
  if (filtered) lowpass = Biquad<3>(ButterworthLowPass2(m.bandwidth_hz, input_rate_hz));
  for (int k = 0; k < 3; ++k) {
    delay_steps[k] = static_cast<int>(std::lround(m.axis_delay_s[k] * input_rate_hz));
  }
  if (delay_steps.maxCoeff() > 0) {
    history.assign(static_cast<size_t>(delay_steps.maxCoeff()) + 1, Eigen::Vector3d::Zero());
  }
}

void ImuModel::Triad::Step(const Eigen::Vector3d& x, Rng* rng) {
  Eigen::Vector3d noise;
  for (int k = 0; k < 3; ++k) noise[k] = noise_sigma * rng->Normal();
  Eigen::Vector3d scaled;
  for (int k = 0; k < 3; ++k) scaled[k] = x[k] * (x[k] >= 0.0 ? scale_positive[k] : scale_negative[k]);
  const Eigen::Vector3d raw = misalign * scaled + model.bias + bias_walk + noise;
  current = filtered ? Eigen::Vector3d(lowpass.Step(raw.array()).matrix()) : raw;
  if (history.empty()) return;
  // The first value fills the line: the sensor has been at rest at it.
  if (!primed) {
    std::fill(history.begin(), history.end(), current);
    primed = true;
  }
  if (++head == history.size()) head = 0;
  history[head] = current;
}

Eigen::Vector3d ImuModel::Triad::Delayed() const {
  if (history.empty()) return current;
  const size_t n = history.size();
  Eigen::Vector3d out;
  for (int k = 0; k < 3; ++k) {
    const size_t d = static_cast<size_t>(delay_steps[k]);
    out[k] = history[head >= d ? head - d : head + n - d][k];
  }
  return out;
}

void ImuModel::Triad::Walk(Rng* rng) {
  if (walk_sigma == 0.0) return;
  for (int k = 0; k < 3; ++k) bias_walk[k] = walk_decay * bias_walk[k] + walk_sigma * rng->Normal();
}

Eigen::Vector3d ImuModel::Triad::Finish(const Eigen::Vector3d& y) const {
  Eigen::Vector3d out = y.cwiseMax(-model.range).cwiseMin(model.range);
  if (model.quantization > 0.0) {
    out = (out / model.quantization).array().round().matrix() * model.quantization;
  }
  return out;
}

ImuModel::ImuModel(const ImuParams& params, double input_rate_hz, uint64_t seed)
    : params_(params), rng_(seed) {
  CONELAB_DEMAND(ValidateImu(params, input_rate_hz).ok());
  accel_.Init(params.accel, input_rate_hz, params.sample_rate_hz);
  gyro_.Init(params.gyro, input_rate_hz, params.sample_rate_hz);
  decimation_ = static_cast<int>(std::lround(input_rate_hz / params.sample_rate_hz));
}

bool ImuModel::Step(double t_s, const Eigen::Vector3d& specific_force_S,
                    const Eigen::Vector3d& rate_S, ImuSample* out) {
  accel_.Step(specific_force_S, &rng_);
  gyro_.Step(rate_S + params_.gyro_g_sensitivity * specific_force_S, &rng_);
  if (++counter_ < decimation_) return false;
  counter_ = 0;
  accel_.Walk(&rng_);
  gyro_.Walk(&rng_);
  out->t_s = t_s;
  out->specific_force_m_s2 = accel_.Finish(accel_.Delayed());
  out->angular_rate_rad_s = gyro_.Finish(gyro_.Delayed());
  return true;
}

}  // namespace conelab
