// The public SQL views a dashboard reads (docs/sql.md), the same in the rig's store (schema 6)
// and the lab's: point_figures (a row per campaign, point, axis and quantity) and device_trends
// (finished campaigns by device serial), both over a view point_summary each store defines from
// its own tables with the same columns. String literals, so a migration can embed them.
// Frozen as schema 6 shipped them: a change is a new migration that drops and makes them again.
#pragma once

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

// `finished_state`: a string literal naming the store's finished state, quoted for SQL.
#define CONELAB_DEVICE_TRENDS_VIEW(finished_state) \
  "CREATE VIEW device_trends AS\n" \
  "SELECT device_serial, device, finished_unix_s, campaign_id, rig_id, campaign_name, point_index,\n" \
  "       motion, freq_hz, freq_x_hz, freq_y_hz, cone_angle_deg, axis, axis_freq_hz, replicates,\n" \
  "       quantity, unit, value, u, expanded_u, k\n" \
  "FROM point_figures\n" \
  "WHERE campaign_state = " finished_state " AND device_serial IS NOT NULL;\n"
