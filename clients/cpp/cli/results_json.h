// The "points" JSON of `conelab sweep --json` and `conelab campaign results --json`, built from
// the wire messages (conelab.v1.PointResult) so both commands print one shape.
#pragma once

#include <string>
#include <vector>

#include "clients/cpp/cli/json_output.h"
#include "conelab/v1/rig_service.pb.h"

namespace conelab::cli {

JsonArray PointsJson(const std::vector<v1::PointResult>& points);

// One budget as JSON: {"combined", "expanded", "fit", "pose", "time_skew", "type_a", "dof",
// "coverage_factor"} (dof 0: infinite).
JsonValue UncertaintyJson(const v1::Uncertainty& u);

// The uncertainties of an axis object (a run's v1::AxisResult or a mean's v1::AxisStatistics):
// sensitivity_u_db, phase_u_deg, relative_drift_u_pct_s (k = 1), the drift's interval
// value -+ U (U = coverage_factor x combined, about 95 %), the steady-state tilt offset with its
// uncertainty, and the budgets.
template <typename AxisMessage>
void AddUncertainties(const AxisMessage& a, JsonValue* out) {
  (*out)["sensitivity_u_db"] = a.sensitivity_u_db();
  (*out)["phase_u_deg"] = a.phase_u_deg();
  (*out)["relative_drift_u_pct_s"] = a.relative_drift_u_pct_s();
  const double drift_expanded = a.uncertainty().relative_drift_pct_s().expanded();
  const double interval[2] = {a.relative_drift_pct_s() - drift_expanded,
                              a.relative_drift_pct_s() + drift_expanded};
  (*out)["relative_drift_interval_pct_s"] = NumberArray(interval, 2);
  (*out)["tilt_offset_deg"] = a.tilt_offset_deg();
  (*out)["tilt_offset_u_deg"] = a.tilt_offset_u_deg();
  JsonValue budget;
  budget["sensitivity_db"] = UncertaintyJson(a.uncertainty().sensitivity_db());
  budget["phase_deg"] = UncertaintyJson(a.uncertainty().phase_deg());
  budget["relative_drift_pct_s"] = UncertaintyJson(a.uncertainty().relative_drift_pct_s());
  budget["tilt_offset_deg"] = UncertaintyJson(a.uncertainty().tilt_offset_deg());
  (*out)["uncertainty"] = std::move(budget);
}
// The table `sweep` and `campaign results` print without --json.
std::string PointsTable(const JsonValue& result);

}  // namespace conelab::cli
