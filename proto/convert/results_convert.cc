#include "proto/convert/results_convert.h"

#include <cmath>
#include <limits>

#include "core/math/units.h"
#include "proto/convert/campaign_convert.h"

namespace conelab {

std::string CampaignStateWord(v1::CampaignState state) {
  std::string name = v1::CampaignState_Name(state);
  const std::string prefix = "CAMPAIGN_STATE_";
  if (name.rfind(prefix, 0) == 0) name = name.substr(prefix.size());
  for (char& c : name) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return name;
}
namespace {

// Infinite degrees of freedom (and more than a million: the same coverage factor) travel as 0
// (JSON has no infinity).
double DofToWire(double dof) { return std::isfinite(dof) && dof <= 1e6 ? dof : 0.0; }
double DofFromWire(double dof) { return dof > 0.0 ? dof : std::numeric_limits<double>::infinity(); }

// One budget in the wire's unit: `scale` converts the rig's (1 or degrees per radian).
v1::Uncertainty UncertaintyMessage(const rig::Uncertainty& u, double scale) {
  v1::Uncertainty m;
  m.set_combined(scale * u.Combined());
  m.set_expanded(u.CoverageFactor() * scale * u.Combined());
  m.set_dof(DofToWire(u.EffectiveDof()));
  m.set_coverage_factor(u.CoverageFactor());
  m.set_fit_dof(DofToWire(u.fit_dof));
  m.set_fit(scale * u.fit);
  m.set_pose(scale * u.pose);
  m.set_time_skew(scale * u.time_skew);
  m.set_type_a(scale * u.type_a);
  return m;
}

rig::Uncertainty UncertaintyFromMessage(const v1::Uncertainty& m, double scale) {
  rig::Uncertainty u;
  u.fit = m.fit() / scale;
  u.pose = m.pose() / scale;
  u.time_skew = m.time_skew() / scale;
  u.type_a = m.type_a() / scale;
  u.fit_dof = DofFromWire(m.fit_dof());
  return u;
}

// The uncertainties of an axis (a run's or a mean's) into its message.
template <typename Message>
void SetUncertainties(const rig::AxisResult& a, Message* m) {
  const double deg = RadToDeg(1.0);
  m->set_sensitivity_u_db(a.sensitivity_u_db.Combined());
  m->set_phase_u_deg(deg * a.phase_u_rad.Combined());
  m->set_relative_drift_u_pct_s(a.relative_drift_u_pct_s.Combined());
  m->set_tilt_offset_deg(RadToDeg(a.tilt_offset_rad));
  m->set_tilt_offset_u_deg(deg * a.tilt_offset_u_rad.Combined());
  v1::UncertaintyBudget* b = m->mutable_uncertainty();
  *b->mutable_sensitivity_db() = UncertaintyMessage(a.sensitivity_u_db, 1.0);
  *b->mutable_phase_deg() = UncertaintyMessage(a.phase_u_rad, deg);
  *b->mutable_relative_drift_pct_s() = UncertaintyMessage(a.relative_drift_u_pct_s, 1.0);
  *b->mutable_tilt_offset_deg() = UncertaintyMessage(a.tilt_offset_u_rad, deg);
}

}  // namespace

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
  SetUncertainties(a, &m);
  return m;
}

v1::PointResult PointHeaderMessage(int index, const rig::TestPointSpec& point) {
  const MotionSpec& motion = point.motion;
  v1::PointResult p;
  const rig::Timeline timeline = rig::TimelineOf(point);
  p.set_settle_s(timeline.settle_s);
  p.set_window_s(timeline.window_s);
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
  p.set_reversed(MotionReversed(motion));
  return p;
}

rig::AxisResult AxisResultFromMessage(const v1::AxisResult& m) {
  rig::AxisResult a;
  a.frequency_hz = m.freq_hz();
  a.platform_amplitude_rad = DegToRad(m.platform_amplitude_deg());
  a.sensor_amplitude_rad = DegToRad(m.sensor_amplitude_deg());
  a.sensitivity_db = m.sensitivity_db();
  a.phase_rad = DegToRad(m.phase_deg());
  a.relative_drift_pct_s = m.relative_drift_pct_s();
  a.residual_rms_rad = DegToRad(m.residual_rms_deg());
  a.command_amplitude_rad = DegToRad(m.command_amplitude_deg());
  a.tracking_gain = m.tracking_gain();
  a.tracking_phase_rad = DegToRad(m.tracking_phase_deg());
  a.platform_drift_rad_s = DegToRad(m.platform_drift_deg_s());
  a.sensor_drift_rad_s = DegToRad(m.sensor_drift_deg_s());
  a.tilt_offset_rad = DegToRad(m.tilt_offset_deg());
  const double deg = RadToDeg(1.0);
  a.sensitivity_u_db = UncertaintyFromMessage(m.uncertainty().sensitivity_db(), 1.0);
  a.phase_u_rad = UncertaintyFromMessage(m.uncertainty().phase_deg(), deg);
  a.relative_drift_u_pct_s = UncertaintyFromMessage(m.uncertainty().relative_drift_pct_s(), 1.0);
  a.tilt_offset_u_rad = UncertaintyFromMessage(m.uncertainty().tilt_offset_deg(), deg);
  return a;
}

v1::AxisStatistics AxisStatisticsMessage(const std::string& axis, const rig::AxisStatistics& s) {
  v1::AxisStatistics m;
  m.set_axis(axis);
  m.set_replicates(s.replicates);
  m.set_freq_hz(s.mean.frequency_hz);
  m.set_platform_amplitude_deg(RadToDeg(s.mean.platform_amplitude_rad));
  m.set_sensor_amplitude_deg(RadToDeg(s.mean.sensor_amplitude_rad));
  m.set_sensitivity_db(s.mean.sensitivity_db);
  m.set_phase_deg(RadToDeg(s.mean.phase_rad));
  m.set_relative_drift_pct_s(s.mean.relative_drift_pct_s);
  m.set_residual_rms_deg(RadToDeg(s.mean.residual_rms_rad));
  m.set_tracking_gain(s.mean.tracking_gain);
  m.set_sensitivity_db_std(s.std.sensitivity_db);
  m.set_platform_amplitude_deg_std(RadToDeg(s.std.platform_amplitude_rad));
  m.set_sensor_amplitude_deg_std(RadToDeg(s.std.sensor_amplitude_rad));
  m.set_phase_deg_std(RadToDeg(s.std.phase_rad));
  m.set_relative_drift_pct_s_std(s.std.relative_drift_pct_s);
  SetUncertainties(s.mean, &m);
  return m;
}

void SummarizePoint(v1::PointResult* point) {
  point->clear_stats();
  for (const char* axis : {"roll", "pitch"}) {
    std::vector<rig::AxisResult> runs;
    for (const v1::AxisResult& a : point->runs()) {
      if (a.axis() == axis) runs.push_back(AxisResultFromMessage(a));
    }
    if (!runs.empty()) *point->add_stats() = AxisStatisticsMessage(axis, rig::Summarize(runs));
  }
}

}  // namespace conelab
