// The store's schema: its migrations, applied in order (storage/campaign_store.h: Migrate).
#include <algorithm>
#include <iterator>
#include <string>

#include "storage/campaign_store.h"
#include "storage/public_views.h"

namespace conelab::storage {
namespace {

// Migrations: migration k takes the schema from version k - 1 to k. Never edit one that shipped;
// append.
const char* const kMigrations[] = {
    // 1: the first schema.
    R"sql(
CREATE TABLE campaigns (
  campaign_id TEXT PRIMARY KEY,
  rig_id TEXT NOT NULL,
  request_id TEXT,
  name TEXT NOT NULL DEFAULT '',
  state TEXT NOT NULL,
  priority INTEGER NOT NULL DEFAULT 0,
  pacing TEXT NOT NULL,
  submitter TEXT NOT NULL DEFAULT '',
  submitted_unix_s REAL NOT NULL,
  started_unix_s REAL NOT NULL DEFAULT 0,
  finished_unix_s REAL NOT NULL DEFAULT 0,
  runs_total INTEGER NOT NULL,
  runs_done INTEGER NOT NULL DEFAULT 0,
  message TEXT NOT NULL DEFAULT '',
  spec BLOB NOT NULL,          -- conelab.v1.CampaignSpec, protobuf binary
  spec_json TEXT NOT NULL,     -- the same, JSON, for people and SQL
  UNIQUE (rig_id, request_id)
);
CREATE INDEX campaigns_by_state ON campaigns (rig_id, state, priority DESC, submitted_unix_s);
CREATE INDEX campaigns_by_time ON campaigns (submitted_unix_s DESC);

CREATE TABLE points (
  campaign_id TEXT NOT NULL REFERENCES campaigns (campaign_id) ON DELETE CASCADE,
  point_index INTEGER NOT NULL,
  motion TEXT NOT NULL,
  freq_hz REAL NOT NULL,
  freq_x_hz REAL NOT NULL,
  freq_y_hz REAL NOT NULL,
  cone_angle_deg REAL NOT NULL,
  PRIMARY KEY (campaign_id, point_index)
);

CREATE TABLE runs (
  campaign_id TEXT NOT NULL,
  point_index INTEGER NOT NULL,
  replicate INTEGER NOT NULL,
  seed INTEGER NOT NULL,
  simulated_s REAL NOT NULL,
  finished_unix_s REAL NOT NULL,
  PRIMARY KEY (campaign_id, point_index, replicate),
  FOREIGN KEY (campaign_id, point_index) REFERENCES points (campaign_id, point_index) ON DELETE CASCADE
);

CREATE TABLE axis_results (
  campaign_id TEXT NOT NULL,
  point_index INTEGER NOT NULL,
  replicate INTEGER NOT NULL,
  axis TEXT NOT NULL,
  freq_hz REAL NOT NULL,
  platform_amplitude_deg REAL NOT NULL,
  sensor_amplitude_deg REAL NOT NULL,
  sensitivity_db REAL NOT NULL,
  phase_deg REAL NOT NULL,
  relative_drift_pct_s REAL NOT NULL,
  residual_rms_deg REAL NOT NULL,
  command_amplitude_deg REAL NOT NULL,
  tracking_gain REAL NOT NULL,
  tracking_phase_deg REAL NOT NULL,
  platform_drift_deg_s REAL NOT NULL,
  sensor_drift_deg_s REAL NOT NULL,
  PRIMARY KEY (campaign_id, point_index, replicate, axis),
  FOREIGN KEY (campaign_id, point_index, replicate)
    REFERENCES runs (campaign_id, point_index, replicate) ON DELETE CASCADE
);

CREATE TABLE replicate_stats (
  campaign_id TEXT NOT NULL,
  point_index INTEGER NOT NULL,
  axis TEXT NOT NULL,
  replicates INTEGER NOT NULL,
  stats BLOB NOT NULL,          -- conelab.v1.AxisStatistics, protobuf binary
  sensitivity_db REAL NOT NULL,
  sensitivity_db_std REAL NOT NULL,
  PRIMARY KEY (campaign_id, point_index, axis),
  FOREIGN KEY (campaign_id, point_index) REFERENCES points (campaign_id, point_index) ON DELETE CASCADE
);

CREATE TABLE trace_chunks (
  campaign_id TEXT NOT NULL,
  point_index INTEGER NOT NULL,
  replicate INTEGER NOT NULL,
  stream TEXT NOT NULL,
  chunk_index INTEGER NOT NULL,
  columns TEXT NOT NULL,        -- comma-separated column names with units
  samples INTEGER NOT NULL,
  data BLOB NOT NULL,           -- storage/trace_codec.h
  PRIMARY KEY (campaign_id, point_index, replicate, stream, chunk_index),
  FOREIGN KEY (campaign_id, point_index, replicate)
    REFERENCES runs (campaign_id, point_index, replicate) ON DELETE CASCADE
);

-- The public view for dashboards: one row per campaign, point, axis and replicate.
CREATE VIEW point_results AS
SELECT c.campaign_id, c.rig_id, c.name AS campaign_name, c.state AS campaign_state,
       p.point_index, p.motion, p.freq_hz, p.freq_x_hz, p.freq_y_hz, p.cone_angle_deg,
       a.axis, a.replicate, a.freq_hz AS axis_freq_hz, a.sensitivity_db, a.phase_deg,
       a.relative_drift_pct_s, a.platform_amplitude_deg, a.sensor_amplitude_deg,
       a.residual_rms_deg, a.tracking_gain, r.finished_unix_s
FROM axis_results a
JOIN runs r USING (campaign_id, point_index, replicate)
JOIN points p USING (campaign_id, point_index)
JOIN campaigns c USING (campaign_id);
)sql",
    // 2: request ids scoped to their submitter (bob's id never finds alice's campaign); the
    // times the server died while running a campaign (crash-loop quarantine); trace chunks of the
    // run in progress, streamed as it runs and moved into trace_chunks with the run. Rebuilds
    // campaigns (SQLite cannot change a table constraint) with foreign keys off; the view is
    // dropped and made again around it.
    R"sql(
DROP VIEW point_results;
CREATE TABLE campaigns_v2 (
  campaign_id TEXT PRIMARY KEY,
  rig_id TEXT NOT NULL,
  request_id TEXT,
  name TEXT NOT NULL DEFAULT '',
  state TEXT NOT NULL,
  priority INTEGER NOT NULL DEFAULT 0,
  pacing TEXT NOT NULL,
  submitter TEXT NOT NULL DEFAULT '',
  submitted_unix_s REAL NOT NULL,
  started_unix_s REAL NOT NULL DEFAULT 0,
  finished_unix_s REAL NOT NULL DEFAULT 0,
  runs_total INTEGER NOT NULL,
  runs_done INTEGER NOT NULL DEFAULT 0,
  message TEXT NOT NULL DEFAULT '',
  spec BLOB NOT NULL,
  spec_json TEXT NOT NULL,
  crashes INTEGER NOT NULL DEFAULT 0,  -- fatal server failures while it ran
  UNIQUE (rig_id, submitter, request_id)
);
INSERT INTO campaigns_v2 (campaign_id, rig_id, request_id, name, state, priority, pacing,
  submitter, submitted_unix_s, started_unix_s, finished_unix_s, runs_total, runs_done, message,
  spec, spec_json)
SELECT campaign_id, rig_id, request_id, name, state, priority, pacing, submitter,
  submitted_unix_s, started_unix_s, finished_unix_s, runs_total, runs_done, message, spec,
  spec_json FROM campaigns;
DROP TABLE campaigns;
ALTER TABLE campaigns_v2 RENAME TO campaigns;
CREATE INDEX campaigns_by_state ON campaigns (rig_id, state, priority DESC, submitted_unix_s);
CREATE INDEX campaigns_by_time ON campaigns (submitted_unix_s DESC);

CREATE TABLE pending_trace_chunks (
  campaign_id TEXT NOT NULL,
  point_index INTEGER NOT NULL,
  replicate INTEGER NOT NULL,
  stream TEXT NOT NULL,
  chunk_index INTEGER NOT NULL,
  columns TEXT NOT NULL,
  samples INTEGER NOT NULL,
  data BLOB NOT NULL,
  PRIMARY KEY (campaign_id, point_index, replicate, stream, chunk_index)
);

CREATE VIEW point_results AS
SELECT c.campaign_id, c.rig_id, c.name AS campaign_name, c.state AS campaign_state,
       p.point_index, p.motion, p.freq_hz, p.freq_x_hz, p.freq_y_hz, p.cone_angle_deg,
       a.axis, a.replicate, a.freq_hz AS axis_freq_hz, a.sensitivity_db, a.phase_deg,
       a.relative_drift_pct_s, a.platform_amplitude_deg, a.sensor_amplitude_deg,
       a.residual_rms_deg, a.tracking_gain, r.finished_unix_s
FROM axis_results a
JOIN runs r USING (campaign_id, point_index, replicate)
JOIN points p USING (campaign_id, point_index)
JOIN campaigns c USING (campaign_id);
)sql",
    // 3: each point's drift protocol (settle time and analysis window [s]); NULL for points
    // stored before it was recorded.
    R"sql(
ALTER TABLE points ADD COLUMN settle_s REAL;
ALTER TABLE points ADD COLUMN window_s REAL;
)sql",
    // 4: each run's standard uncertainties (k = 1) and the steady-state tilt offset, the budgets
    // as conelab.v1.UncertaintyBudget (protobuf binary); NULL for runs stored before (read as 0).
    // The view gains the three uncertainties.
    R"sql(
ALTER TABLE axis_results ADD COLUMN sensitivity_u_db REAL;
ALTER TABLE axis_results ADD COLUMN phase_u_deg REAL;
ALTER TABLE axis_results ADD COLUMN relative_drift_u_pct_s REAL;
ALTER TABLE axis_results ADD COLUMN tilt_offset_deg REAL;
ALTER TABLE axis_results ADD COLUMN tilt_offset_u_deg REAL;
ALTER TABLE axis_results ADD COLUMN uncertainty BLOB;
DROP VIEW point_results;
CREATE VIEW point_results AS
SELECT c.campaign_id, c.rig_id, c.name AS campaign_name, c.state AS campaign_state,
       p.point_index, p.motion, p.freq_hz, p.freq_x_hz, p.freq_y_hz, p.cone_angle_deg,
       a.axis, a.replicate, a.freq_hz AS axis_freq_hz, a.sensitivity_db, a.phase_deg,
       a.relative_drift_pct_s, a.platform_amplitude_deg, a.sensor_amplitude_deg,
       a.residual_rms_deg, a.tracking_gain, r.finished_unix_s,
       a.sensitivity_u_db, a.phase_u_deg, a.relative_drift_u_pct_s
FROM axis_results a
JOIN runs r USING (campaign_id, point_index, replicate)
JOIN points p USING (campaign_id, point_index)
JOIN campaigns c USING (campaign_id);
)sql",
    // 5: the device's correction time constant at rest with each point (NULL before: read as 0).
    R"sql(
ALTER TABLE points ADD COLUMN filter_time_constant_s REAL;
)sql",
    // 6: SQL for dashboards. Each point's statistics (replicate means) as columns with their
    // standard u, expanded U and coverage factor (filled from the blob at open for rows stored
    // before); the inclinometer's serial with each campaign (NULL before: not recorded); the
    // public views point_summary (a row per campaign, point and axis), point_figures (the same
    // in long format: a row per quantity) and device_trends (finished campaigns by device serial
    // over time). docs/sql.md documents them.
    R"sql(
ALTER TABLE campaigns ADD COLUMN device_serial TEXT;
ALTER TABLE replicate_stats ADD COLUMN sensitivity_u_db REAL;
ALTER TABLE replicate_stats ADD COLUMN sensitivity_expanded_u_db REAL;
ALTER TABLE replicate_stats ADD COLUMN sensitivity_k REAL;
ALTER TABLE replicate_stats ADD COLUMN phase_deg REAL;
ALTER TABLE replicate_stats ADD COLUMN phase_u_deg REAL;
ALTER TABLE replicate_stats ADD COLUMN phase_expanded_u_deg REAL;
ALTER TABLE replicate_stats ADD COLUMN phase_k REAL;
ALTER TABLE replicate_stats ADD COLUMN relative_drift_pct_s REAL;
ALTER TABLE replicate_stats ADD COLUMN relative_drift_u_pct_s REAL;
ALTER TABLE replicate_stats ADD COLUMN relative_drift_expanded_u_pct_s REAL;
ALTER TABLE replicate_stats ADD COLUMN relative_drift_k REAL;
ALTER TABLE replicate_stats ADD COLUMN tilt_offset_deg REAL;
ALTER TABLE replicate_stats ADD COLUMN tilt_offset_u_deg REAL;
ALTER TABLE replicate_stats ADD COLUMN tilt_offset_expanded_u_deg REAL;
ALTER TABLE replicate_stats ADD COLUMN tilt_offset_k REAL;
ALTER TABLE replicate_stats ADD COLUMN axis_freq_hz REAL;
CREATE INDEX campaigns_by_device ON campaigns (device_serial, finished_unix_s);
CREATE VIEW point_summary AS
SELECT c.campaign_id, c.rig_id, c.name AS campaign_name, c.state AS campaign_state,
       COALESCE(NULLIF(json_extract(c.spec_json, '$.points[' || p.point_index || '].device'), ''),
                NULLIF(json_extract(c.spec_json, '$.device'), ''), 'bw-vg500') AS device,
       c.device_serial, c.submitted_unix_s, c.finished_unix_s,
       p.point_index, p.motion, p.freq_hz, p.freq_x_hz, p.freq_y_hz, p.cone_angle_deg,
       p.settle_s, p.window_s, s.axis, s.axis_freq_hz, s.replicates,
       s.sensitivity_db, s.sensitivity_db_std, s.sensitivity_u_db, s.sensitivity_expanded_u_db, s.sensitivity_k,
       s.phase_deg, s.phase_u_deg, s.phase_expanded_u_deg, s.phase_k,
       s.relative_drift_pct_s, s.relative_drift_u_pct_s, s.relative_drift_expanded_u_pct_s, s.relative_drift_k,
       s.tilt_offset_deg, s.tilt_offset_u_deg, s.tilt_offset_expanded_u_deg, s.tilt_offset_k
FROM replicate_stats s
JOIN points p USING (campaign_id, point_index)
JOIN campaigns c USING (campaign_id);
)sql" CONELAB_POINT_FIGURES_VIEW CONELAB_DEVICE_TRENDS_VIEW(
        "'CAMPAIGN_STATE_FINISHED'",
        // A lab's health checks (its request ids chk-…) check the rig, not the device mounted.
        " AND campaign_id NOT IN (SELECT campaign_id FROM campaigns WHERE request_id LIKE 'chk-%')"),
    // 7: states in the views as the lower-case words the CLI and the API's JSON print
    // ('finished', not 'CAMPAIGN_STATE_FINISHED'); each point's std of the phase and the drift,
    // its amplitudes (with their std) and tracking gain as columns; each run's expanded
    // uncertainties and coverage factors as columns (all filled at open for rows stored before:
    // from the blobs). point_results gains the run's tilt offset, tracking phase, drifts and
    // those U and k; point_summary the new statistics; point_figures a std column.
    R"sql(
ALTER TABLE replicate_stats ADD COLUMN phase_deg_std REAL;
ALTER TABLE replicate_stats ADD COLUMN relative_drift_pct_s_std REAL;
ALTER TABLE replicate_stats ADD COLUMN platform_amplitude_deg REAL;
ALTER TABLE replicate_stats ADD COLUMN platform_amplitude_deg_std REAL;
ALTER TABLE replicate_stats ADD COLUMN sensor_amplitude_deg REAL;
ALTER TABLE replicate_stats ADD COLUMN sensor_amplitude_deg_std REAL;
ALTER TABLE replicate_stats ADD COLUMN tracking_gain REAL;
ALTER TABLE axis_results ADD COLUMN sensitivity_expanded_u_db REAL;
ALTER TABLE axis_results ADD COLUMN sensitivity_k REAL;
ALTER TABLE axis_results ADD COLUMN phase_expanded_u_deg REAL;
ALTER TABLE axis_results ADD COLUMN phase_k REAL;
ALTER TABLE axis_results ADD COLUMN relative_drift_expanded_u_pct_s REAL;
ALTER TABLE axis_results ADD COLUMN relative_drift_k REAL;
ALTER TABLE axis_results ADD COLUMN tilt_offset_expanded_u_deg REAL;
ALTER TABLE axis_results ADD COLUMN tilt_offset_k REAL;
DROP VIEW device_trends;
DROP VIEW point_figures;
DROP VIEW point_summary;
DROP VIEW point_results;
CREATE VIEW point_results AS
SELECT c.campaign_id, c.rig_id, c.name AS campaign_name,
       lower(replace(c.state, 'CAMPAIGN_STATE_', '')) AS campaign_state,
       p.point_index, p.motion, p.freq_hz, p.freq_x_hz, p.freq_y_hz, p.cone_angle_deg,
       a.axis, a.replicate, a.freq_hz AS axis_freq_hz, a.sensitivity_db, a.phase_deg,
       a.relative_drift_pct_s, a.platform_amplitude_deg, a.sensor_amplitude_deg,
       a.residual_rms_deg, a.tracking_gain, r.finished_unix_s,
       a.sensitivity_u_db, a.phase_u_deg, a.relative_drift_u_pct_s,
       a.tilt_offset_deg, a.tilt_offset_u_deg, a.command_amplitude_deg, a.tracking_phase_deg,
       a.platform_drift_deg_s, a.sensor_drift_deg_s,
       a.sensitivity_expanded_u_db, a.sensitivity_k, a.phase_expanded_u_deg, a.phase_k,
       a.relative_drift_expanded_u_pct_s, a.relative_drift_k, a.tilt_offset_expanded_u_deg, a.tilt_offset_k,
       c.device_serial,
       -- the run's seed as the API's uint64, in decimal (SQLite's integers are signed: a seed
       -- of 2^63 or more is stored negative, 2^64 below its value)
       CASE WHEN r.seed >= 0 THEN CAST(r.seed AS TEXT)
            ELSE CAST((r.seed + 9223372036854775807 + 1) / 10 + 922337203685477580 +
                      ((r.seed + 9223372036854775807 + 1) % 10 + 8) / 10 AS TEXT) ||
                 CAST(((r.seed + 9223372036854775807 + 1) % 10 + 8) % 10 AS TEXT) END AS seed
FROM axis_results a
JOIN runs r USING (campaign_id, point_index, replicate)
JOIN points p USING (campaign_id, point_index)
JOIN campaigns c USING (campaign_id);
CREATE VIEW point_summary AS
SELECT c.campaign_id, c.rig_id, c.name AS campaign_name,
       lower(replace(c.state, 'CAMPAIGN_STATE_', '')) AS campaign_state,
       COALESCE(NULLIF(json_extract(c.spec_json, '$.points[' || p.point_index || '].device'), ''),
                NULLIF(json_extract(c.spec_json, '$.device'), ''), 'bw-vg500') AS device,
       c.device_serial, c.submitted_unix_s, c.finished_unix_s,
       p.point_index, p.motion, p.freq_hz, p.freq_x_hz, p.freq_y_hz, p.cone_angle_deg,
       p.settle_s, p.window_s, s.axis, s.axis_freq_hz, s.replicates,
       s.sensitivity_db, s.sensitivity_db_std, s.sensitivity_u_db, s.sensitivity_expanded_u_db, s.sensitivity_k,
       s.phase_deg, s.phase_u_deg, s.phase_expanded_u_deg, s.phase_k,
       s.relative_drift_pct_s, s.relative_drift_u_pct_s, s.relative_drift_expanded_u_pct_s, s.relative_drift_k,
       s.tilt_offset_deg, s.tilt_offset_u_deg, s.tilt_offset_expanded_u_deg, s.tilt_offset_k,
       )sql" CONELAB_POINT_SUMMARY_7_COLUMNS R"sql(
FROM replicate_stats s
JOIN points p USING (campaign_id, point_index)
JOIN campaigns c USING (campaign_id);
)sql" CONELAB_POINT_FIGURES_VIEW_7 CONELAB_DEVICE_TRENDS_VIEW(
        "'finished'",
        " AND campaign_id NOT IN (SELECT campaign_id FROM campaigns WHERE request_id LIKE 'chk-%')"),
};

}  // namespace

Status Migrate(Database* db, int target_version) {
  CONELAB_RETURN_IF_ERROR(
      db->Execute("CREATE TABLE IF NOT EXISTS meta (key TEXT PRIMARY KEY, value TEXT NOT NULL)"));
  int version = 0;
  {
    // Finalized before any migration runs: DROP refuses to run beside an open statement.
    StatusOr<Statement> read = db->Prepare("SELECT value FROM meta WHERE key = 'schema_version'");
    if (!read.ok()) return read.status();
    StatusOr<bool> row = read->Step();
    if (!row.ok()) return row.status();
    if (*row) version = std::stoi(read->ColumnText(0));
  }
  const int latest = std::min(target_version, static_cast<int>(std::size(kMigrations)));
  if (version > static_cast<int>(std::size(kMigrations))) {
    return FailedPrecondition("database schema version " + std::to_string(version) +
                              " is newer than this conelab (" + std::to_string(latest) + ")");
  }
  if (version >= latest) return Status::Ok();
  // Foreign keys off while tables are rebuilt (they cannot change inside a transaction); each
  // migration checks them itself before it commits.
  CONELAB_RETURN_IF_ERROR(db->Execute("PRAGMA foreign_keys=OFF"));
  Status migrated = Status::Ok();
  for (int v = version; v < latest && migrated.ok(); ++v) {
    Transaction t(db);
    migrated = t.Begin();
    if (migrated.ok()) migrated = db->Execute(kMigrations[v]);
    if (migrated.ok()) {
      StatusOr<Statement> check = db->Prepare("PRAGMA foreign_key_check");
      StatusOr<bool> violation = check.ok() ? check->Step() : StatusOr<bool>(check.status());
      if (!violation.ok()) {
        migrated = violation.status();
      } else if (*violation) {
        migrated = Internal("migration " + std::to_string(v + 1) + " broke a foreign key");
      }
    }
    if (migrated.ok()) {
      migrated = db->Execute("INSERT OR REPLACE INTO meta VALUES ('schema_version', '" +
                             std::to_string(v + 1) + "')");
    }
    if (migrated.ok()) migrated = t.Commit();
  }
  CONELAB_RETURN_IF_ERROR(db->Execute("PRAGMA foreign_keys=ON"));
  return migrated;
}

}  // namespace conelab::storage
