// The public SQL views a dashboard reads (docs/sql.md), the same in the rig's store (schema 6)
// and the lab's: point_figures (a row per campaign, point, axis and quantity) and device_trends
// (finished campaigns by device serial), both over a view point_summary each store defines from
// its own tables with the same columns. String literals, so a migration can embed them.
// Frozen as schema 6 shipped them: a change is a new migration that drops and makes them again.
#pragma once

#include <array>

#include "conelab/v1/rig_service.pb.h"

#define CONELAB_POINT_FIGURES_VIEW \
  "CREATE VIEW point_figures AS\n" \
  "SELECT campaign_id, rig_id, campaign_name, campaign_state, device, device_serial, finished_unix_s,\n" \
  "       point_index, motion, freq_hz, freq_x_hz, freq_y_hz, cone_angle_deg, axis, axis_freq_hz,\n" \
  "       replicates, 'sensitivity' AS quantity, 'dB' AS unit, sensitivity_db AS value,\n" \
  "       sensitivity_u_db AS u, sensitivity_expanded_u_db AS expanded_u, sensitivity_k AS k\n" \
  "FROM point_summary\n" \
  "UNION ALL\n" \
  "SELECT campaign_id, rig_id, campaign_name, campaign_state, device, device_serial, finished_unix_s,\n" \
  "       point_index, motion, freq_hz, freq_x_hz, freq_y_hz, cone_angle_deg, axis, axis_freq_hz,\n" \
  "       replicates, 'phase', 'deg', phase_deg, phase_u_deg, phase_expanded_u_deg, phase_k\n" \
  "FROM point_summary\n" \
  "UNION ALL\n" \
  "SELECT campaign_id, rig_id, campaign_name, campaign_state, device, device_serial, finished_unix_s,\n" \
  "       point_index, motion, freq_hz, freq_x_hz, freq_y_hz, cone_angle_deg, axis, axis_freq_hz,\n" \
  "       replicates, 'relative_drift', '%/s', relative_drift_pct_s, relative_drift_u_pct_s,\n" \
  "       relative_drift_expanded_u_pct_s, relative_drift_k\n" \
  "FROM point_summary\n" \
  "UNION ALL\n" \
  "SELECT campaign_id, rig_id, campaign_name, campaign_state, device, device_serial, finished_unix_s,\n" \
  "       point_index, motion, freq_hz, freq_x_hz, freq_y_hz, cone_angle_deg, axis, axis_freq_hz,\n" \
  "       replicates, 'tilt_offset', 'deg', tilt_offset_deg, tilt_offset_u_deg, tilt_offset_expanded_u_deg,\n" \
  "       tilt_offset_k\n" \
  "FROM point_summary;\n"

// `finished_state`: a string literal naming the store's finished state, quoted for SQL;
// `and_also`: more of the WHERE clause ("" or " AND ...").
#define CONELAB_DEVICE_TRENDS_VIEW(finished_state, and_also) \
  "CREATE VIEW device_trends AS\n" \
  "SELECT device_serial, device, finished_unix_s, campaign_id, rig_id, campaign_name, point_index,\n" \
  "       motion, freq_hz, freq_x_hz, freq_y_hz, cone_angle_deg, axis, axis_freq_hz, replicates,\n" \
  "       quantity, unit, value, u, expanded_u, k\n" \
  "FROM point_figures\n" \
  "WHERE campaign_state = " finished_state " AND device_serial IS NOT NULL" and_also ";\n"

namespace conelab::storage {

// The figures of one axis's statistics as the stores keep them in columns for point_summary (the
// rig's replicate_stats, the lab's lab_point_stats), in this order: S, its std, u, U and k; the
// phase's value, u, U, k; V_p's; the tilt offset's; the axis's fitted frequency.
inline constexpr const char* kStatsColumns =
    "sensitivity_db, sensitivity_db_std, sensitivity_u_db, sensitivity_expanded_u_db, sensitivity_k, "
    "phase_deg, phase_u_deg, phase_expanded_u_deg, phase_k, "
    "relative_drift_pct_s, relative_drift_u_pct_s, relative_drift_expanded_u_pct_s, relative_drift_k, "
    "tilt_offset_deg, tilt_offset_u_deg, tilt_offset_expanded_u_deg, tilt_offset_k, axis_freq_hz";
inline constexpr int kStatsColumnCount = 18;

inline std::array<double, kStatsColumnCount> StatsFigures(const v1::AxisStatistics& a) {
  const v1::UncertaintyBudget& b = a.uncertainty();
  return {a.sensitivity_db(), a.sensitivity_db_std(), a.sensitivity_u_db(), b.sensitivity_db().expanded(),
          b.sensitivity_db().coverage_factor(), a.phase_deg(), a.phase_u_deg(), b.phase_deg().expanded(),
          b.phase_deg().coverage_factor(), a.relative_drift_pct_s(), a.relative_drift_u_pct_s(),
          b.relative_drift_pct_s().expanded(), b.relative_drift_pct_s().coverage_factor(), a.tilt_offset_deg(),
          a.tilt_offset_u_deg(), b.tilt_offset_deg().expanded(), b.tilt_offset_deg().coverage_factor(), a.freq_hz()};
}

}  // namespace conelab::storage
