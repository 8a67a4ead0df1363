#include "proto/convert/results_convert.h"

#include "core/analysis/statistics.h"
#include "core/math/units.h"
#include "proto/convert/campaign_convert.h"

namespace conelab {

v1::AxisResult AxisResultMessage(const std::string& axis, int replicate, const rig::AxisResult& a) {
  v1::AxisResult m;
  m.set_axis(axis);
  m.set_replicate(replicate);
  m.set_freq_hz(a.frequency_hz);
  m.set_platform_amplitude_deg(RadToDeg(a.platform_amplitude_rad));
  m.set_sensor_amplitude_deg(RadToDeg(a.sensor_amplitude_rad));
  m.set_sensitivity_db(a.sensitivity_db);
  m.set_phase_deg(RadToDeg(a.phase_rad));
  m.set_relative_drift_pct_s(a.relative_drift_pct_s);
  m.set_residual_rms_deg(RadToDeg(a.residual_rms_rad));
  m.set_command_amplitude_deg(RadToDeg(a.command_amplitude_rad));
  m.set_tracking_gain(a.tracking_gain);
  m.set_tracking_phase_deg(RadToDeg(a.tracking_phase_rad));
  m.set_platform_drift_deg_s(RadToDeg(a.platform_drift_rad_s));
  m.set_sensor_drift_deg_s(RadToDeg(a.sensor_drift_rad_s));
  return m;
}

v1::PointResult PointHeaderMessage(int index, const MotionSpec& motion) {
  v1::PointResult p;
  p.set_point_index(index);
  p.set_motion(MotionName(motion));
  double fx = FastestFrequency(motion), fy = fx;
  if (const auto* d = std::get_if<DualFrequencyCone>(&motion)) {
    fx = d->frequency_x_hz;
    fy = d->frequency_y_hz;
  }
  p.set_freq_hz(fx);
  p.set_freq_x_hz(fx);
  p.set_freq_y_hz(fy);
  p.set_cone_angle_deg(RadToDeg(MotionAmplitude(motion)));
  if (const auto* a = std::get_if<AttitudeCone>(&motion)) {
    p.mutable_deflection()->set_phi_deg(RadToDeg(a->deflection.roll_rad));
    p.mutable_deflection()->set_theta_deg(RadToDeg(a->deflection.pitch_rad));
    p.mutable_deflection()->set_psi_deg(RadToDeg(a->deflection.yaw_rad));
  }
  if (const auto* t = std::get_if<TurntableSwing>(&motion)) {
    p.set_swing_axis(t->axis == SwingAxis::kRoll ? "roll" : "pitch");
  }
  return p;
}

v1::AxisStatistics AxisStatisticsOf(const std::string& axis, const std::vector<v1::AxisResult>& runs) {
  auto column = [&](double (v1::AxisResult::*get)() const) {
    std::vector<double> v;
    v.reserve(runs.size());
    for (const v1::AxisResult& r : runs) v.push_back((r.*get)());
    return v;
  };
  v1::AxisStatistics s;
  s.set_axis(axis);
  s.set_replicates(static_cast<int>(runs.size()));
  s.set_freq_hz(Mean(column(&v1::AxisResult::freq_hz)));
  s.set_platform_amplitude_deg(Mean(column(&v1::AxisResult::platform_amplitude_deg)));
  s.set_sensor_amplitude_deg(Mean(column(&v1::AxisResult::sensor_amplitude_deg)));
  s.set_sensitivity_db(Mean(column(&v1::AxisResult::sensitivity_db)));
  s.set_phase_deg(Mean(column(&v1::AxisResult::phase_deg)));
  s.set_relative_drift_pct_s(Mean(column(&v1::AxisResult::relative_drift_pct_s)));
  s.set_residual_rms_deg(Mean(column(&v1::AxisResult::residual_rms_deg)));
  s.set_tracking_gain(Mean(column(&v1::AxisResult::tracking_gain)));
  s.set_sensitivity_db_std(SampleStd(column(&v1::AxisResult::sensitivity_db)));
  s.set_platform_amplitude_deg_std(SampleStd(column(&v1::AxisResult::platform_amplitude_deg)));
  s.set_sensor_amplitude_deg_std(SampleStd(column(&v1::AxisResult::sensor_amplitude_deg)));
  s.set_phase_deg_std(SampleStd(column(&v1::AxisResult::phase_deg)));
  s.set_relative_drift_pct_s_std(SampleStd(column(&v1::AxisResult::relative_drift_pct_s)));
  return s;
}

void SummarizePoint(v1::PointResult* point) {
  point->clear_stats();
  for (const char* axis : {"roll", "pitch"}) {
    std::vector<v1::AxisResult> runs;
    for (const v1::AxisResult& a : point->runs()) {
      if (a.axis() == axis) runs.push_back(a);
    }
    if (!runs.empty()) *point->add_stats() = AxisStatisticsOf(axis, runs);
  }
}

}  // namespace conelab
