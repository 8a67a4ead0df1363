// The public SQL views a dashboard reads (docs/sql.md), the same in the rig's store and the
// lab's: point_figures (a row per campaign, point, axis and quantity) and device_trends
// (finished campaigns by device serial), both over a view point_summary each store defines from
// its own tables with the same columns. String literals, so a migration can embed them.
// Each is frozen as the schema that shipped it (CONELAB_POINT_FIGURES_VIEW: schema 6;
// CONELAB_POINT_FIGURES_VIEW_7: schema 7): a change is a new migration that drops and makes them
// again.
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

// Schema 7: with each quantity's std over the replicates (NULL where none is kept).
#define CONELAB_POINT_FIGURES_VIEW_7_PART(quantity, unit, value, std, u, expanded_u, k) \
  "SELECT campaign_id, rig_id, campaign_name, campaign_state, device, device_serial, finished_unix_s,\n" \
  "       point_index, motion, freq_hz, freq_x_hz, freq_y_hz, cone_angle_deg, axis, axis_freq_hz,\n" \
  "       replicates, '" quantity "' AS quantity, '" unit "' AS unit, " value " AS value, " std " AS std,\n" \
  "       " u " AS u, " expanded_u " AS expanded_u, " k " AS k\n" \
  "FROM point_summary\n"
#define CONELAB_POINT_FIGURES_VIEW_7 \
  "CREATE VIEW point_figures AS\n" \
  CONELAB_POINT_FIGURES_VIEW_7_PART("sensitivity", "dB", "sensitivity_db", "sensitivity_db_std", \
                                    "sensitivity_u_db", "sensitivity_expanded_u_db", "sensitivity_k") \
  "UNION ALL\n" \
  CONELAB_POINT_FIGURES_VIEW_7_PART("phase", "deg", "phase_deg", "phase_deg_std", "phase_u_deg", \
                                    "phase_expanded_u_deg", "phase_k") \
  "UNION ALL\n" \
  CONELAB_POINT_FIGURES_VIEW_7_PART("relative_drift", "%/s", "relative_drift_pct_s", \
                                    "relative_drift_pct_s_std", "relative_drift_u_pct_s", \
                                    "relative_drift_expanded_u_pct_s", "relative_drift_k") \
  "UNION ALL\n" \
  CONELAB_POINT_FIGURES_VIEW_7_PART("tilt_offset", "deg", "tilt_offset_deg", "NULL", "tilt_offset_u_deg", \
                                    "tilt_offset_expanded_u_deg", "tilt_offset_k") \
  ";\n"

// The columns point_summary has from schema 7 on, after the schema-6 ones: the replicates' std of
// the phase and the drift, the amplitudes with their std, the tracking gain.
#define CONELAB_POINT_SUMMARY_7_COLUMNS \
  "s.phase_deg_std, s.relative_drift_pct_s_std, s.platform_amplitude_deg, s.platform_amplitude_deg_std,\n" \
  "       s.sensor_amplitude_deg, s.sensor_amplitude_deg_std, s.tracking_gain"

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
// phase's value, u, U, k; V_p's; the tilt offset's; the axis's fitted frequency (schema 6); the
// std of the phase and of V_p, the amplitudes with their std, the tracking gain (schema 7).
inline constexpr const char* kStatsColumns =
    "sensitivity_db, sensitivity_db_std, sensitivity_u_db, sensitivity_expanded_u_db, sensitivity_k, "
    "phase_deg, phase_u_deg, phase_expanded_u_deg, phase_k, "
    "relative_drift_pct_s, relative_drift_u_pct_s, relative_drift_expanded_u_pct_s, relative_drift_k, "
    "tilt_offset_deg, tilt_offset_u_deg, tilt_offset_expanded_u_deg, tilt_offset_k, axis_freq_hz, "
    "phase_deg_std, relative_drift_pct_s_std, platform_amplitude_deg, platform_amplitude_deg_std, "
    "sensor_amplitude_deg, sensor_amplitude_deg_std, tracking_gain";
inline constexpr int kStatsColumnCount = 25;
// The columns schema 7 added (the last of kStatsColumns), as "name REAL" for ALTER TABLE.
inline constexpr std::array<const char*, 7> kStatsColumns7 = {
    "phase_deg_std", "relative_drift_pct_s_std", "platform_amplitude_deg", "platform_amplitude_deg_std",
    "sensor_amplitude_deg", "sensor_amplitude_deg_std", "tracking_gain"};

// Each run's expanded uncertainties and coverage factors (from its budget) as the stores keep them
// in columns for point_results (the rig's axis_results, the lab's lab_axis_results), schema 7.
inline constexpr std::array<const char*, 8> kRunUncertaintyColumns = {
    "sensitivity_expanded_u_db", "sensitivity_k", "phase_expanded_u_deg", "phase_k",
    "relative_drift_expanded_u_pct_s", "relative_drift_k", "tilt_offset_expanded_u_deg", "tilt_offset_k"};

inline std::array<double, 8> RunUncertaintyFigures(const v1::UncertaintyBudget& b) {
  return {b.sensitivity_db().expanded(), b.sensitivity_db().coverage_factor(), b.phase_deg().expanded(),
          b.phase_deg().coverage_factor(), b.relative_drift_pct_s().expanded(),
          b.relative_drift_pct_s().coverage_factor(), b.tilt_offset_deg().expanded(),
          b.tilt_offset_deg().coverage_factor()};
}

inline std::array<double, kStatsColumnCount> StatsFigures(const v1::AxisStatistics& a) {
  const v1::UncertaintyBudget& b = a.uncertainty();
  return {a.sensitivity_db(), a.sensitivity_db_std(), a.sensitivity_u_db(), b.sensitivity_db().expanded(),
          b.sensitivity_db().coverage_factor(), a.phase_deg(), a.phase_u_deg(), b.phase_deg().expanded(),
          b.phase_deg().coverage_factor(), a.relative_drift_pct_s(), a.relative_drift_u_pct_s(),
          b.relative_drift_pct_s().expanded(), b.relative_drift_pct_s().coverage_factor(), a.tilt_offset_deg(),
          a.tilt_offset_u_deg(), b.tilt_offset_deg().expanded(), b.tilt_offset_deg().coverage_factor(), a.freq_hz(),
          a.phase_deg_std(), a.relative_drift_pct_s_std(), a.platform_amplitude_deg(), a.platform_amplitude_deg_std(),
          a.sensor_amplitude_deg(), a.sensor_amplitude_deg_std(), a.tracking_gain()};
}

}  // namespace conelab::storage
