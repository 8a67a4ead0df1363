#include "clients/cpp/cli/results_json.h"

#include <cstdio>

namespace conelab::cli {
namespace {

JsonValue StatsJson(const v1::AxisStatistics& s) {
  JsonValue out;
  out.Set("freq_hz", s.freq_hz());
  out.Set("platform_amplitude_deg", s.platform_amplitude_deg());
  out.Set("sensor_amplitude_deg", s.sensor_amplitude_deg());
  out.Set("sensitivity_db", s.sensitivity_db());
  out.Set("phase_deg", s.phase_deg());
  out.Set("relative_drift_pct_s", s.relative_drift_pct_s());
  out.Set("residual_rms_deg", s.residual_rms_deg());
  out.Set("sensitivity_db_std", s.sensitivity_db_std());
  out.Set("platform_amplitude_deg_std", s.platform_amplitude_deg_std());
  out.Set("sensor_amplitude_deg_std", s.sensor_amplitude_deg_std());
  out.Set("phase_deg_std", s.phase_deg_std());
  out.Set("relative_drift_pct_s_std", s.relative_drift_pct_s_std());
  out.Set("tracking_gain", s.tracking_gain());
  out.Set("replicates", s.replicates());
  return out;
}

std::string Cell(const JsonValue* axis, const char* key, const char* format) {
  if (axis == nullptr || axis->Get(key) == nullptr) return "";
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, format, axis->Get(key)->Number());
  return buffer;
}

}  // namespace

JsonValue::Array PointsJson(const std::vector<v1::PointResult>& points) {
  JsonValue::Array out;
  for (const v1::PointResult& p : points) {
    JsonValue j;
    j.Set("motion", p.motion());
    j.Set("freq_hz", p.freq_hz());
    j.Set("freq_x_hz", p.freq_x_hz());
    j.Set("freq_y_hz", p.freq_y_hz());
    j.Set("cone_angle_deg", p.cone_angle_deg());
    j.Set("point_index", p.point_index());
    if (p.motion() == "attitude") {
      const double d[3] = {p.deflection().phi_deg(), p.deflection().theta_deg(),
                           p.deflection().psi_deg()};
      j.Set("deflection_deg", NumberArray(d, 3));
    }
    if (!p.swing_axis().empty()) j.Set("axis", p.swing_axis());
    JsonValue axes = JsonValue::EmptyObject();
    for (const v1::AxisStatistics& s : p.stats()) axes.Set(s.axis(), StatsJson(s));
    j.Set("axes", std::move(axes));
    out.push_back(std::move(j));
  }
  return out;
}

std::string PointsTable(const JsonValue& result) {
  std::string out;
  char line[256];
  std::snprintf(line, sizeof line, "%-10s %6s %6s %7s | %9s %7s %8s %9s | %9s %7s %8s %9s\n",
                "motion", "fx Hz", "fy Hz", "cone°", "roll S dB", "std", "phase°", "drift%/s",
                "pitch S", "std", "phase°", "drift%/s");
  out += line;
  for (const JsonValue& p : *result.Get("points")->array()) {
    const JsonValue* axes = p.Get("axes");
    const JsonValue* roll = axes->Get("roll");
    const JsonValue* pitch = axes->Get("pitch");
    std::snprintf(line, sizeof line, "%-10s %6.2f %6.2f %7.3f | %9s %7s %8s %9s | %9s %7s %8s %9s\n",
                  p.Get("motion")->String()->c_str(), p.Get("freq_x_hz")->Number(),
                  p.Get("freq_y_hz")->Number(), p.Get("cone_angle_deg")->Number(),
                  Cell(roll, "sensitivity_db", "%.4f").c_str(),
                  Cell(roll, "sensitivity_db_std", "%.4f").c_str(),
                  Cell(roll, "phase_deg", "%.2f").c_str(),
                  Cell(roll, "relative_drift_pct_s", "%.4f").c_str(),
                  Cell(pitch, "sensitivity_db", "%.4f").c_str(),
                  Cell(pitch, "sensitivity_db_std", "%.4f").c_str(),
                  Cell(pitch, "phase_deg", "%.2f").c_str(),
                  Cell(pitch, "relative_drift_pct_s", "%.4f").c_str());
    out += line;
  }
  return out;
}

}  // namespace conelab::cli
