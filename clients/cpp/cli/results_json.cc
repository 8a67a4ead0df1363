#include "clients/cpp/cli/results_json.h"

#include <algorithm>
#include <cstdio>

#include "clients/cpp/cli/text_table.h"
#include "core/common/format.h"

namespace conelab::cli {
namespace {

JsonValue StatsJson(const v1::AxisStatistics& s) {
  JsonValue out;
  out["freq_hz"] = s.freq_hz();
  out["platform_amplitude_deg"] = s.platform_amplitude_deg();
  out["sensor_amplitude_deg"] = s.sensor_amplitude_deg();
  out["sensitivity_db"] = s.sensitivity_db();
  out["phase_deg"] = s.phase_deg();
  out["relative_drift_pct_s"] = s.relative_drift_pct_s();
  out["residual_rms_deg"] = s.residual_rms_deg();
  out["sensitivity_db_std"] = s.sensitivity_db_std();
  out["platform_amplitude_deg_std"] = s.platform_amplitude_deg_std();
  out["sensor_amplitude_deg_std"] = s.sensor_amplitude_deg_std();
  out["phase_deg_std"] = s.phase_deg_std();
  out["relative_drift_pct_s_std"] = s.relative_drift_pct_s_std();
  out["tracking_gain"] = s.tracking_gain();
  out["replicates"] = s.replicates();
  AddUncertainties(s, &out);
  return out;
}

}  // namespace

JsonValue UncertaintyJson(const v1::Uncertainty& u) {
  JsonValue out;
  out["combined"] = u.combined();
  out["expanded"] = u.expanded();
  out["fit"] = u.fit();
  out["pose"] = u.pose();
  out["time_skew"] = u.time_skew();
  out["type_a"] = u.type_a();
  out["dof"] = u.dof();
  out["coverage_factor"] = u.coverage_factor();
  return out;
}

JsonArray PointsJson(const std::vector<v1::PointResult>& points) {
  JsonArray out;
  for (const v1::PointResult& p : points) {
    JsonValue j;
    j["motion"] = p.motion();
    j["freq_hz"] = p.freq_hz();
    j["freq_x_hz"] = p.freq_x_hz();
    j["freq_y_hz"] = p.freq_y_hz();
    j["cone_angle_deg"] = p.cone_angle_deg();
    j["point_index"] = p.point_index();
    if (p.motion() == "attitude") {
      const double d[3] = {p.deflection().phi_deg(), p.deflection().theta_deg(),
                           p.deflection().psi_deg()};
      j["deflection_deg"] = NumberArray(d, 3);
    }
    if (!p.swing_axis().empty()) j["axis"] = p.swing_axis();
    if (p.reversed()) j["reversed"] = true;
    // The drift protocol the point ran (0: stored before it was recorded).
    j["settle_s"] = p.settle_s();
    j["window_s"] = p.window_s();
    // The device's correction time constant at rest (0: ideal, or stored before it was).
    j["filter_time_constant_s"] = p.filter_time_constant_s();
    if (!p.rig_id().empty()) j["rig_id"] = p.rig_id();  // a lab's results: the rig that ran it
    if (p.provenance_size() > 0) {
      JsonArray sources;
      for (const v1::Provenance& s : p.provenance()) {
        JsonValue source;
        source["rig_id"] = s.rig_id();
        source["version"] = s.version();
        source["backend"] = s.backend();
        source["geometry_digest"] = s.geometry_digest();
        source["device"] = s.device();
        source["device_serial"] = s.device_serial();
        source["seed"] = std::to_string(s.seed());  // a uint64: exact as text
        source["servo_rate_hz"] = s.servo_rate_hz();
        sources.push_back(std::move(source));
      }
      j["provenance"] = std::move(sources);
    }
    JsonValue axes = JsonValue::object();
    for (const v1::AxisStatistics& s : p.stats()) axes[s.axis()] = StatsJson(s);
    j["axes"] = std::move(axes);
    out.push_back(std::move(j));
  }
  return out;
}

std::string PointsTable(const JsonValue& result) {
  // Per point and axis: S, the phase and V_p, each with its standard uncertainty u (k = 1) and,
  // over two or more replicates, their std. The expanded U and k: --json, or `conelab report`.
  const JsonValue& points = result.at("points");
  if (points.empty()) {
    const JsonValue* state = Member(result, "state");
    return state == nullptr ? "no results\n" : "no results yet (the campaign is " + state->get<std::string>() + ")\n";
  }
  int most_replicates = 0;
  for (const JsonValue& p : points) {
    for (const auto& [axis, a] : p.at("axes").items()) {
      if (const JsonValue* n = Member(a, "replicates")) most_replicates = std::max(most_replicates, n->get<int>());
    }
  }
  const bool with_std = most_replicates > 1;  // one replicate has no spread to show
  struct Quantity {
    const char* name;
    const char* unit;
    const char* value;
    const char* u;
    const char* std;
    int decimals;
  };
  const Quantity quantities[] = {
      {"S", "dB", "sensitivity_db", "sensitivity_u_db", "sensitivity_db_std", 4},
      {"phase", "°", "phase_deg", "phase_u_deg", "phase_deg_std", 2},
      {"V_p", "%/s", "relative_drift_pct_s", "relative_drift_u_pct_s", "relative_drift_pct_s_std", 4}};
  TextTable table;
  using Align = TextTable::Align;
  table.AddColumn("#");
  table.AddColumn("motion", Align::kLeft);
  table.AddColumn("fx [Hz]");
  table.AddColumn("fy [Hz]");
  table.AddColumn("cone [°]");
  for (const char* axis : {"roll", "pitch"}) {
    bool first = true;
    for (const Quantity& q : quantities) {
      const std::string unit = std::string(" [") + q.unit + "]";
      table.AddColumn((first ? std::string(axis) + " " : "") + q.name + unit, Align::kRight, /*group_break=*/first);
      table.AddColumn("u" + unit);
      if (with_std) table.AddColumn("std" + unit);
      first = false;
    }
  }
  auto cell = [](const JsonValue* object, const char* key, int decimals) -> std::string {
    const JsonValue* v = object == nullptr ? nullptr : Member(*object, key);
    return v == nullptr || !v->is_number() ? "" : FormatFixed(v->get<double>(), decimals);
  };
  auto frequency = [](const JsonValue& p, const char* key) {
    return FormatNumber(p.at(key).get<double>());  // every digit the point was given
  };
  for (const JsonValue& p : points) {
    std::string motion = p.at("motion").get<std::string>();
    if (const JsonValue* axis = Member(p, "axis")) motion += " " + axis->get<std::string>();  // a swing's axis
    std::vector<std::string> row = {std::to_string(p.at("point_index").get<int64_t>()), motion,
                                    frequency(p, "freq_x_hz"), frequency(p, "freq_y_hz"),
                                    cell(&p, "cone_angle_deg", 3)};
    for (const char* axis : {"roll", "pitch"}) {
      const JsonValue* a = Member(p.at("axes"), axis);
      for (const Quantity& q : quantities) {
        row.push_back(cell(a, q.value, q.decimals));
        row.push_back(cell(a, q.u, q.decimals));
        if (with_std) row.push_back(cell(a, q.std, q.decimals));
      }
    }
    table.AddRow(std::move(row));
  }
  std::string out = table.Render();
  out += "u: standard uncertainty (k = 1; U and k: --json or conelab report)";
  out += with_std ? "; std: over " + std::to_string(most_replicates) + " replicates\n"
                  : "; one replicate: no std\n";
  return out;
}

}  // namespace conelab::cli
