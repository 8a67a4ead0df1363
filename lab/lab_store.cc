#include "lab/lab_store.h"

#include <algorithm>
#include <cstdio>
#include <iterator>
#include <limits>
#include <optional>
#include <set>

#include <spdlog/spdlog.h>

#include "proto/convert/results_convert.h"
#include "storage/public_views.h"
#include "storage/sqlite.h"

namespace conelab::lab {
namespace {

constexpr const char* kSchema = R"sql(
CREATE TABLE IF NOT EXISTS lab_meta (key TEXT PRIMARY KEY, value TEXT NOT NULL);
INSERT OR IGNORE INTO lab_meta VALUES ('schema_version', '1');
CREATE TABLE IF NOT EXISTS lab_campaigns (
  sequence INTEGER PRIMARY KEY AUTOINCREMENT,
  campaign_id TEXT NOT NULL UNIQUE,
  submitter TEXT NOT NULL,
  request_id TEXT,
  state INTEGER NOT NULL,
  campaign BLOB NOT NULL,      -- conelab.v1.LabCampaign
  spec BLOB NOT NULL,          -- conelab.v1.CampaignSpec, resolved
  pacing INTEGER NOT NULL,
  tags TEXT NOT NULL DEFAULT '',
  UNIQUE (submitter, request_id)
);
CREATE TABLE IF NOT EXISTS lab_points (
  campaign_id TEXT NOT NULL REFERENCES lab_campaigns(campaign_id),
  point_index INTEGER NOT NULL,
  rig_id TEXT NOT NULL,
  result BLOB NOT NULL,        -- conelab.v1.PointResult
  finished INTEGER NOT NULL DEFAULT 0,  -- it has its statistics: every replicate is in
  PRIMARY KEY (campaign_id, point_index)
);
CREATE TABLE IF NOT EXISTS lab_axis_results (
  campaign_id TEXT NOT NULL,
  point_index INTEGER NOT NULL,
  rig_id TEXT NOT NULL,
  motion TEXT NOT NULL,
  freq_hz REAL, freq_x_hz REAL, freq_y_hz REAL, cone_angle_deg REAL,
  axis TEXT NOT NULL,
  replicate INTEGER NOT NULL,
  axis_freq_hz REAL, sensitivity_db REAL, phase_deg REAL, relative_drift_pct_s REAL,
  platform_amplitude_deg REAL, sensor_amplitude_deg REAL, residual_rms_deg REAL,
  tracking_gain REAL, sensitivity_u_db REAL, phase_u_deg REAL, relative_drift_u_pct_s REAL,
  tilt_offset_deg REAL, tilt_offset_u_deg REAL, command_amplitude_deg REAL, tracking_phase_deg REAL,
  platform_drift_deg_s REAL, sensor_drift_deg_s REAL,
  sensitivity_expanded_u_db REAL, sensitivity_k REAL, phase_expanded_u_deg REAL, phase_k REAL,
  relative_drift_expanded_u_pct_s REAL, relative_drift_k REAL, tilt_offset_expanded_u_deg REAL,
  tilt_offset_k REAL,
  PRIMARY KEY (campaign_id, point_index, axis, replicate)
);
CREATE TABLE IF NOT EXISTS lab_health_checks (
  rig_id TEXT NOT NULL, unix_s REAL NOT NULL, passed INTEGER NOT NULL,
  sensitivity_roll_db REAL, sensitivity_pitch_db REAL, phase_roll_deg REAL, phase_pitch_deg REAL,
  note TEXT NOT NULL DEFAULT ''
);
CREATE TABLE IF NOT EXISTS lab_rig_states (
  rig_id TEXT PRIMARY KEY, admin_state TEXT NOT NULL, reason TEXT NOT NULL DEFAULT ''
);
CREATE TABLE IF NOT EXISTS lab_campaign_names (
  campaign_id TEXT PRIMARY KEY, name TEXT NOT NULL, state_name TEXT NOT NULL
);
-- Where each point's runs come from, per rig that ran some (PointResult.provenance).
CREATE TABLE IF NOT EXISTS lab_provenance (
  campaign_id TEXT NOT NULL, point_index INTEGER NOT NULL, rig_id TEXT NOT NULL,
  rig_version TEXT NOT NULL, backend TEXT NOT NULL, geometry_digest TEXT NOT NULL,
  device TEXT NOT NULL, device_serial TEXT NOT NULL,
  seed TEXT NOT NULL,          -- decimal: a uint64
  servo_rate_hz REAL,
  PRIMARY KEY (campaign_id, point_index, rig_id)
);
-- The campaigns' times, and each finished point's statistics per axis (replicate means with
-- their uncertainties): what the public views point_summary, point_figures and device_trends
-- read (docs/sql.md), as the rig store's do.
CREATE TABLE IF NOT EXISTS lab_campaign_times (
  campaign_id TEXT PRIMARY KEY, submitted_unix_s REAL NOT NULL, finished_unix_s REAL NOT NULL
);
CREATE TABLE IF NOT EXISTS lab_point_stats (
  campaign_id TEXT NOT NULL, point_index INTEGER NOT NULL, axis TEXT NOT NULL,
  rig_id TEXT NOT NULL, device TEXT NOT NULL, device_serial TEXT,
  motion TEXT NOT NULL, freq_hz REAL, freq_x_hz REAL, freq_y_hz REAL, cone_angle_deg REAL,
  settle_s REAL, window_s REAL, replicates INTEGER NOT NULL,
  sensitivity_db REAL, sensitivity_db_std REAL, sensitivity_u_db REAL, sensitivity_expanded_u_db REAL,
  sensitivity_k REAL, phase_deg REAL, phase_u_deg REAL, phase_expanded_u_deg REAL, phase_k REAL,
  relative_drift_pct_s REAL, relative_drift_u_pct_s REAL, relative_drift_expanded_u_pct_s REAL,
  relative_drift_k REAL, tilt_offset_deg REAL, tilt_offset_u_deg REAL, tilt_offset_expanded_u_deg REAL,
  tilt_offset_k REAL, axis_freq_hz REAL,
  phase_deg_std REAL, relative_drift_pct_s_std REAL, platform_amplitude_deg REAL,
  platform_amplitude_deg_std REAL, sensor_amplitude_deg REAL, sensor_amplitude_deg_std REAL,
  tracking_gain REAL,
  PRIMARY KEY (campaign_id, point_index, axis)
);
)sql";

// The public views, made anew at every open (their columns grow with the schema), after the
// tables have every column they read.
constexpr const char* kViews = R"sql(
DROP VIEW IF EXISTS point_results;  -- made anew: its columns grow with the schema
CREATE VIEW point_results AS
SELECT a.campaign_id, a.rig_id, c.name AS campaign_name, c.state_name AS campaign_state,
       a.point_index, a.motion, a.freq_hz, a.freq_x_hz, a.freq_y_hz, a.cone_angle_deg,
       a.axis, a.replicate, a.axis_freq_hz, a.sensitivity_db, a.phase_deg,
       a.relative_drift_pct_s, a.platform_amplitude_deg, a.sensor_amplitude_deg,
       a.residual_rms_deg, a.tracking_gain, a.sensitivity_u_db, a.phase_u_deg,
       a.relative_drift_u_pct_s,
       p.rig_version, p.backend, p.geometry_digest, p.device, p.device_serial, p.seed,
       a.tilt_offset_deg, a.tilt_offset_u_deg, a.command_amplitude_deg, a.tracking_phase_deg,
       a.platform_drift_deg_s, a.sensor_drift_deg_s,
       a.sensitivity_expanded_u_db, a.sensitivity_k, a.phase_expanded_u_deg, a.phase_k,
       a.relative_drift_expanded_u_pct_s, a.relative_drift_k, a.tilt_offset_expanded_u_deg, a.tilt_offset_k
FROM lab_axis_results a
JOIN lab_campaign_names c USING (campaign_id)
LEFT JOIN lab_provenance p
  ON p.campaign_id = a.campaign_id AND p.point_index = a.point_index AND p.rig_id = a.rig_id
WHERE a.campaign_id NOT LIKE 'chk-%';  -- health checks: lab_health_checks
DROP VIEW IF EXISTS device_trends;
DROP VIEW IF EXISTS point_figures;
DROP VIEW IF EXISTS point_summary;
CREATE VIEW point_summary AS
SELECT s.campaign_id, s.rig_id, c.name AS campaign_name, c.state_name AS campaign_state,
       s.device, s.device_serial, COALESCE(t.submitted_unix_s, 0) AS submitted_unix_s,
       COALESCE(t.finished_unix_s, 0) AS finished_unix_s,
       s.point_index, s.motion, s.freq_hz, s.freq_x_hz, s.freq_y_hz, s.cone_angle_deg,
       s.settle_s, s.window_s, s.axis, s.axis_freq_hz, s.replicates,
       s.sensitivity_db, s.sensitivity_db_std, s.sensitivity_u_db, s.sensitivity_expanded_u_db, s.sensitivity_k,
       s.phase_deg, s.phase_u_deg, s.phase_expanded_u_deg, s.phase_k,
       s.relative_drift_pct_s, s.relative_drift_u_pct_s, s.relative_drift_expanded_u_pct_s, s.relative_drift_k,
       s.tilt_offset_deg, s.tilt_offset_u_deg, s.tilt_offset_expanded_u_deg, s.tilt_offset_k,
       )sql" CONELAB_POINT_SUMMARY_7_COLUMNS R"sql(
FROM lab_point_stats s
JOIN lab_campaign_names c USING (campaign_id)
LEFT JOIN lab_campaign_times t USING (campaign_id)
WHERE s.campaign_id NOT LIKE 'chk-%';
)sql" CONELAB_POINT_FIGURES_VIEW_7 CONELAB_DEVICE_TRENDS_VIEW("'finished'", "");

std::string JoinTags(const std::vector<std::string>& tags) {
  std::string out;
  for (const std::string& t : tags) out += (out.empty() ? "" : ",") + t;
  return out;
}

std::vector<std::string> SplitTags(const std::string& text) {
  std::vector<std::string> out;
  size_t start = 0;
  while (start < text.size()) {
    const size_t comma = text.find(',', start);
    const size_t end = comma == std::string::npos ? text.size() : comma;
    if (end > start) out.push_back(text.substr(start, end - start));
    start = end + 1;
  }
  return out;
}

}  // namespace

StatusOr<std::unique_ptr<LabStore>> LabStore::Open(const std::string& path) {
  StatusOr<std::unique_ptr<storage::Database>> db = storage::Database::Open(path);
  if (!db.ok()) return db.status();
  CONELAB_RETURN_IF_ERROR((*db)->Execute(kSchema));
  std::unique_ptr<LabStore> store(new LabStore(*std::move(db)));
  CONELAB_RETURN_IF_ERROR(store->AddFinishedColumn());
  CONELAB_RETURN_IF_ERROR(store->AddSchema7Columns());
  CONELAB_RETURN_IF_ERROR(store->db_->Execute(kViews));
  CONELAB_RETURN_IF_ERROR(store->FillViewTables());
  return store;
}

StatusOr<std::vector<std::pair<std::string, v1::PointResult>>> LabStore::StoredPoints(const char* sql) {
  std::vector<std::pair<std::string, v1::PointResult>> points;
  StatusOr<storage::Statement> q = db_->Prepare(sql);
  if (!q.ok()) return q.status();
  while (true) {
    StatusOr<bool> row = q->Step();
    if (!row.ok()) return row.status();
    if (!*row) break;
    v1::PointResult p;
    if (p.ParseFromString(q->ColumnBlob(1))) points.emplace_back(q->ColumnText(0), std::move(p));
  }
  return points;
}

Status LabStore::AddSchema7Columns() {
  storage::Transaction tx(db_.get());
  CONELAB_RETURN_IF_ERROR(tx.Begin());
  std::vector<std::pair<const char*, std::string>> missing;  // table, column
  auto find_missing = [&](const char* table, const auto& columns) -> Status {
    for (const char* column : columns) {
      StatusOr<storage::Statement> q =
          db_->Prepare(std::string("SELECT 1 FROM pragma_table_info('") + table + "') WHERE name = ?");
      if (!q.ok()) return q.status();
      q->Bind(1, std::string_view(column));
      StatusOr<bool> found = q->Step();
      if (!found.ok()) return found.status();
      if (!*found) missing.emplace_back(table, column);
    }
    return Status::Ok();
  };
  CONELAB_RETURN_IF_ERROR(find_missing("lab_point_stats", storage::kStatsColumns7));
  CONELAB_RETURN_IF_ERROR(find_missing(
      "lab_axis_results", std::array<const char*, 6>{"tilt_offset_deg", "tilt_offset_u_deg", "command_amplitude_deg",
                                                     "tracking_phase_deg", "platform_drift_deg_s",
                                                     "sensor_drift_deg_s"}));
  CONELAB_RETURN_IF_ERROR(find_missing("lab_axis_results", storage::kRunUncertaintyColumns));
  if (missing.empty()) return Status::Ok();
  for (const auto& [table, column] : missing) {
    CONELAB_RETURN_IF_ERROR(db_->Execute(std::string("ALTER TABLE ") + table + " ADD COLUMN " + column + " REAL"));
  }
  // Every stored point's rows again, with the new columns.
  StatusOr<std::vector<std::pair<std::string, v1::PointResult>>> points =
      StoredPoints("SELECT campaign_id, result FROM lab_points");
  if (!points.ok()) return points.status();
  for (const auto& [campaign_id, p] : *points) {
    CONELAB_RETURN_IF_ERROR(PutAxisResults(campaign_id, p));
    CONELAB_RETURN_IF_ERROR(PutStats(campaign_id, p));
  }
  return tx.Commit();
}

Status LabStore::AddFinishedColumn() {
  // lab_points.finished from each stored point: the column added to a database from before it,
  // and every row not marked finished looked at again (a labd from before it writes 0 into a
  // migrated database). One parse per unfinished point, once per start.
  storage::Transaction tx(db_.get());
  CONELAB_RETURN_IF_ERROR(tx.Begin());
  bool present = false;
  {
    StatusOr<storage::Statement> columns =
        db_->Prepare("SELECT 1 FROM pragma_table_info('lab_points') WHERE name = 'finished'");
    if (!columns.ok()) return columns.status();
    StatusOr<bool> found = columns->Step();
    if (!found.ok()) return found.status();
    present = *found;
  }
  if (!present) {
    CONELAB_RETURN_IF_ERROR(db_->Execute("ALTER TABLE lab_points ADD COLUMN finished INTEGER NOT NULL DEFAULT 0"));
  }
  std::vector<std::pair<std::string, int>> finished;
  {
    StatusOr<storage::Statement> open =
        db_->Prepare("SELECT campaign_id, point_index, result FROM lab_points WHERE finished = 0");
    if (!open.ok()) return open.status();
    while (true) {
      StatusOr<bool> row = open->Step();
      if (!row.ok()) return row.status();
      if (!*row) break;
      v1::PointResult p;
      if (!p.ParseFromString(open->ColumnBlob(2))) {
        spdlog::warn("store: point {} of {} does not parse: it runs again",
                     static_cast<long long>(open->ColumnInt(1)), open->ColumnText(0));
      } else if (p.stats_size() > 0) {
        finished.emplace_back(open->ColumnText(0), static_cast<int>(open->ColumnInt(1)));
      }
    }
  }
  StatusOr<storage::Statement> mark =
      db_->Prepare("UPDATE lab_points SET finished = 1 WHERE campaign_id = ? AND point_index = ?");
  if (!mark.ok()) return mark.status();
  for (const auto& [campaign_id, index] : finished) {
    mark->Reset();
    mark->Bind(1, campaign_id).Bind(2, index);
    CONELAB_RETURN_IF_ERROR(mark->Run());
  }
  return tx.Commit();
}

StatusOr<std::set<int>> LabStore::FinishedPoints(const std::string& campaign_id, int first, int count) {
  std::lock_guard<std::mutex> lock(mutex_);
  // Finished points, and with a block of replicates the points holding each of that block's.
  StatusOr<storage::Statement> select = db_->Prepare(
      count > 0 ? "SELECT point_index FROM lab_points WHERE campaign_id = ? AND finished = 1 UNION "
                  "SELECT point_index FROM lab_axis_results WHERE campaign_id = ? AND replicate >= ? AND "
                  "replicate < ? GROUP BY point_index HAVING COUNT(DISTINCT replicate) = ?"
                : "SELECT point_index FROM lab_points WHERE campaign_id = ? AND finished = 1");
  if (!select.ok()) return select.status();
  select->Bind(1, campaign_id);
  if (count > 0) select->Bind(2, campaign_id).Bind(3, first).Bind(4, first + count).Bind(5, count);
  std::set<int> out;
  while (true) {
    StatusOr<bool> row = select->Step();
    if (!row.ok()) return row.status();
    if (!*row) break;
    out.insert(static_cast<int>(select->ColumnInt(0)));
  }
  return out;
}

Status LabStore::Insert(LabCampaignRow* row, std::string* existing_id) {
  std::lock_guard<std::mutex> lock(mutex_);
  storage::Transaction tx(db_.get());
  CONELAB_RETURN_IF_ERROR(tx.Begin());
  if (!row->request_id.empty()) {
    StatusOr<storage::Statement> find = db_->Prepare(
        "SELECT campaign_id FROM lab_campaigns WHERE submitter = ? AND request_id = ?");
    if (!find.ok()) return find.status();
    find->Bind(1, row->campaign.submitter()).Bind(2, row->request_id);
    StatusOr<bool> found = find->Step();
    if (!found.ok()) return found.status();
    if (*found) {
      *existing_id = find->ColumnText(0);
      return Status(StatusCode::kAlreadyExists, "request_id was used for " + *existing_id);
    }
  }
  StatusOr<storage::Statement> insert = db_->Prepare(
      "INSERT INTO lab_campaigns (campaign_id, submitter, request_id, state, campaign, spec, "
      "pacing, tags) VALUES (?, ?, ?, ?, ?, ?, ?, ?)");
  if (!insert.ok()) return insert.status();
  const std::string campaign = row->campaign.SerializeAsString();
  const std::string spec = row->spec.SerializeAsString();
  insert->Bind(1, row->campaign.campaign_id()).Bind(2, row->campaign.submitter());
  if (row->request_id.empty()) {
    insert->BindNull(3);
  } else {
    insert->Bind(3, row->request_id);
  }
  insert->Bind(4, static_cast<int>(row->campaign.state()))
      .BindBlob(5, campaign.data(), campaign.size())
      .BindBlob(6, spec.data(), spec.size())
      .Bind(7, static_cast<int>(row->pacing))
      .Bind(8, JoinTags(row->tags));
  CONELAB_RETURN_IF_ERROR(insert->Run());
  row->sequence = db_->LastInsertRowId();
  StatusOr<storage::Statement> name = db_->Prepare(
      "INSERT OR REPLACE INTO lab_campaign_names VALUES (?, ?, ?)");
  if (!name.ok()) return name.status();
  name->Bind(1, row->campaign.campaign_id()).Bind(2, row->campaign.name())
      .Bind(3, CampaignStateWord(row->campaign.state()));
  CONELAB_RETURN_IF_ERROR(name->Run());
  CONELAB_RETURN_IF_ERROR(PutTimes(row->campaign));
  return tx.Commit();
}

Status LabStore::PutTimes(const v1::LabCampaign& c) {
  StatusOr<storage::Statement> times = db_->Prepare("INSERT OR REPLACE INTO lab_campaign_times VALUES (?, ?, ?)");
  if (!times.ok()) return times.status();
  times->Bind(1, c.campaign_id()).Bind(2, c.created_unix_s()).Bind(3, c.finished_unix_s());
  return times->Run();
}

Status LabStore::PutStats(const std::string& campaign_id, const v1::PointResult& result) {
  StatusOr<storage::Statement> clear =
      db_->Prepare("DELETE FROM lab_point_stats WHERE campaign_id = ? AND point_index = ?");
  if (!clear.ok()) return clear.status();
  clear->Bind(1, campaign_id).Bind(2, result.point_index());
  CONELAB_RETURN_IF_ERROR(clear->Run());
  if (result.stats_size() == 0) return Status::Ok();
  StatusOr<storage::Statement> put = db_->Prepare(
      std::string("INSERT INTO lab_point_stats (campaign_id, point_index, axis, rig_id, device, device_serial, "
                  "motion, freq_hz, freq_x_hz, freq_y_hz, cone_angle_deg, settle_s, window_s, replicates, ") +
      storage::kStatsColumns + ") VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, "
      "?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)");
  static_assert(storage::kStatsColumnCount == 25, "a ? for each of kStatsColumns");
  if (!put.ok()) return put.status();
  // The device as the lab sent it and the serial of the rig that ran the point's first runs.
  const v1::Provenance* source = result.provenance_size() > 0 ? &result.provenance(0) : nullptr;
  for (const v1::AxisStatistics& a : result.stats()) {
    put->Reset();
    put->Bind(1, campaign_id).Bind(2, result.point_index()).Bind(3, a.axis()).Bind(4, result.rig_id())
        .Bind(5, source != nullptr && !source->device().empty() ? source->device() : "bw-vg500");
    if (source != nullptr && !source->device_serial().empty()) {
      put->Bind(6, source->device_serial());
    } else {
      put->BindNull(6);
    }
    put->Bind(7, result.motion()).Bind(8, result.freq_hz()).Bind(9, result.freq_x_hz()).Bind(10, result.freq_y_hz())
        .Bind(11, result.cone_angle_deg()).Bind(12, result.settle_s()).Bind(13, result.window_s())
        .Bind(14, a.replicates());
    // The table's columns after replicates are storage::kStatsColumns, in their order.
    const std::array<double, storage::kStatsColumnCount> figures = storage::StatsFigures(a);
    for (int k = 0; k < storage::kStatsColumnCount; ++k) put->Bind(15 + k, figures[static_cast<size_t>(k)]);
    CONELAB_RETURN_IF_ERROR(put->Run());
  }
  return Status::Ok();
}

Status LabStore::FillViewTables() {
  // A database from before the views: each campaign's times and each finished point's
  // statistics, once (later writes keep them).
  storage::Transaction tx(db_.get());
  CONELAB_RETURN_IF_ERROR(tx.Begin());
  std::vector<v1::LabCampaign> campaigns;
  {
    StatusOr<storage::Statement> q = db_->Prepare(
        "SELECT campaign FROM lab_campaigns WHERE campaign_id NOT IN (SELECT campaign_id FROM lab_campaign_times)");
    if (!q.ok()) return q.status();
    while (true) {
      StatusOr<bool> row = q->Step();
      if (!row.ok()) return row.status();
      if (!*row) break;
      v1::LabCampaign c;
      if (c.ParseFromString(q->ColumnBlob(0))) campaigns.push_back(std::move(c));
    }
  }
  for (const v1::LabCampaign& c : campaigns) CONELAB_RETURN_IF_ERROR(PutTimes(c));
  StatusOr<std::vector<std::pair<std::string, v1::PointResult>>> points = StoredPoints(
      "SELECT campaign_id, result FROM lab_points p WHERE finished = 1 AND NOT EXISTS "
      "(SELECT 1 FROM lab_point_stats s WHERE s.campaign_id = p.campaign_id AND s.point_index = p.point_index)");
  if (!points.ok()) return points.status();
  for (const auto& [campaign_id, p] : *points) CONELAB_RETURN_IF_ERROR(PutStats(campaign_id, p));
  return tx.Commit();
}

Status LabStore::Update(const LabCampaignRow& row) {
  std::lock_guard<std::mutex> lock(mutex_);
  storage::Transaction tx(db_.get());
  CONELAB_RETURN_IF_ERROR(tx.Begin());
  v1::LabCampaign stored = row.campaign;
  stored.clear_queue_position();
  const std::string campaign = stored.SerializeAsString();
  StatusOr<storage::Statement> update =
      db_->Prepare("UPDATE lab_campaigns SET state = ?, campaign = ? WHERE campaign_id = ?");
  if (!update.ok()) return update.status();
  update->Bind(1, static_cast<int>(row.campaign.state()))
      .BindBlob(2, campaign.data(), campaign.size())
      .Bind(3, row.campaign.campaign_id());
  CONELAB_RETURN_IF_ERROR(update->Run());
  StatusOr<storage::Statement> name =
      db_->Prepare("UPDATE lab_campaign_names SET state_name = ? WHERE campaign_id = ?");
  if (!name.ok()) return name.status();
  name->Bind(1, CampaignStateWord(row.campaign.state())).Bind(2, row.campaign.campaign_id());
  CONELAB_RETURN_IF_ERROR(name->Run());
  CONELAB_RETURN_IF_ERROR(PutTimes(row.campaign));
  return tx.Commit();
}

StatusOr<std::vector<LabCampaignRow>> LabStore::LoadAll() {
  std::lock_guard<std::mutex> lock(mutex_);
  StatusOr<storage::Statement> select = db_->Prepare(
      "SELECT sequence, campaign, spec, pacing, tags, COALESCE(request_id, '') "
      "FROM lab_campaigns ORDER BY sequence");
  if (!select.ok()) return select.status();
  std::vector<LabCampaignRow> out;
  while (true) {
    StatusOr<bool> row = select->Step();
    if (!row.ok()) return row.status();
    if (!*row) break;
    LabCampaignRow r;
    r.sequence = select->ColumnInt(0);
    if (!r.campaign.ParseFromString(select->ColumnBlob(1)) ||
        !r.spec.ParseFromString(select->ColumnBlob(2))) {
      return Status(StatusCode::kDataLoss, "lab_campaigns row " + std::to_string(r.sequence) +
                                               " does not parse");
    }
    r.pacing = static_cast<v1::Pacing>(select->ColumnInt(3));
    r.tags = SplitTags(select->ColumnText(4));
    r.request_id = select->ColumnText(5);
    out.push_back(std::move(r));
  }
  return out;
}

StatusOr<std::optional<v1::PointResult>> LabStore::Held(const std::string& campaign_id, int point_index) {
  StatusOr<storage::Statement> held =
      db_->Prepare("SELECT result FROM lab_points WHERE campaign_id = ? AND point_index = ?");
  if (!held.ok()) return held.status();
  held->Bind(1, campaign_id).Bind(2, point_index);
  StatusOr<bool> found = held->Step();
  if (!found.ok()) return found.status();
  if (!*found) return std::optional<v1::PointResult>();
  v1::PointResult existing;
  if (!existing.ParseFromString(held->ColumnBlob(0))) {
    return Status(StatusCode::kDataLoss, "a stored point of " + campaign_id + " does not parse");
  }
  return std::optional<v1::PointResult>(std::move(existing));
}

StatusOr<bool> LabStore::PutPoint(const std::string& campaign_id, const v1::PointResult& result) {
  std::lock_guard<std::mutex> lock(mutex_);
  storage::Transaction tx(db_.get());
  CONELAB_RETURN_IF_ERROR(tx.Begin());
  {
    // Finished once already: the lab keeps the first rig's (a point is never there twice).
    StatusOr<storage::Statement> held =
        db_->Prepare("SELECT 1 FROM lab_points WHERE campaign_id = ? AND point_index = ? AND finished = 1");
    if (!held.ok()) return held.status();
    held->Bind(1, campaign_id).Bind(2, result.point_index());
    StatusOr<bool> finished = held->Step();
    if (!finished.ok()) return finished.status();
    if (*finished) return false;
  }
  CONELAB_RETURN_IF_ERROR(Write(campaign_id, result));
  CONELAB_RETURN_IF_ERROR(tx.Commit());
  return true;
}

StatusOr<bool> LabStore::MergeReplicates(const std::string& campaign_id, const v1::PointResult& runs,
                                         int first, int count, int total) {
  std::lock_guard<std::mutex> lock(mutex_);
  storage::Transaction tx(db_.get());
  CONELAB_RETURN_IF_ERROR(tx.Begin());
  StatusOr<std::optional<v1::PointResult>> held = Held(campaign_id, runs.point_index());
  if (!held.ok()) return held.status();
  if (*held && (*held)->stats_size() > 0) return false;
  v1::PointResult merged = runs;
  merged.clear_runs();
  merged.clear_stats();
  std::vector<v1::AxisResult> all;
  if (*held) {
    for (const v1::AxisResult& a : (*held)->runs()) {
      if (a.replicate() < first || a.replicate() >= first + count) all.push_back(a);
    }
  }
  for (const v1::AxisResult& a : runs.runs()) all.push_back(a);
  // One provenance per rig: this block's rig replaces its own earlier entry.
  merged.clear_provenance();
  if (*held) {
    for (const v1::Provenance& p : (*held)->provenance()) {
      const bool replaced = std::any_of(runs.provenance().begin(), runs.provenance().end(),
                                        [&](const v1::Provenance& q) { return q.rig_id() == p.rig_id(); });
      if (!replaced) *merged.add_provenance() = p;
    }
  }
  for (const v1::Provenance& p : runs.provenance()) *merged.add_provenance() = p;
  std::stable_sort(all.begin(), all.end(), [](const v1::AxisResult& a, const v1::AxisResult& b) {
    return a.replicate() != b.replicate() ? a.replicate() < b.replicate() : a.axis() > b.axis();
  });
  std::set<int> replicates;
  std::string rigs;  // the rigs that ran its replicates, in the order of their first replicate
  for (const v1::AxisResult& a : all) {
    replicates.insert(a.replicate());
    *merged.add_runs() = a;
    if (!a.rig_id().empty() && ("," + rigs + ",").find("," + a.rig_id() + ",") == std::string::npos) {
      rigs += (rigs.empty() ? "" : ",") + a.rig_id();
    }
  }
  merged.set_rig_id(rigs);
  if (static_cast<int>(replicates.size()) == total) SummarizePoint(&merged);
  CONELAB_RETURN_IF_ERROR(Write(campaign_id, merged));
  CONELAB_RETURN_IF_ERROR(tx.Commit());
  return true;
}

Status LabStore::Write(const std::string& campaign_id, const v1::PointResult& result) {
  StatusOr<storage::Statement> unsource =
      db_->Prepare("DELETE FROM lab_provenance WHERE campaign_id = ? AND point_index = ?");
  if (!unsource.ok()) return unsource.status();
  unsource->Bind(1, campaign_id).Bind(2, result.point_index());
  CONELAB_RETURN_IF_ERROR(unsource->Run());
  StatusOr<storage::Statement> source =
      db_->Prepare("INSERT OR REPLACE INTO lab_provenance VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?)");
  if (!source.ok()) return source.status();
  for (const v1::Provenance& p : result.provenance()) {
    source->Reset();
    source->Bind(1, campaign_id).Bind(2, result.point_index()).Bind(3, p.rig_id()).Bind(4, p.version())
        .Bind(5, p.backend()).Bind(6, p.geometry_digest()).Bind(7, p.device()).Bind(8, p.device_serial())
        .Bind(9, std::to_string(p.seed())).Bind(10, p.servo_rate_hz());
    CONELAB_RETURN_IF_ERROR(source->Run());
  }
  const std::string blob = result.SerializeAsString();
  StatusOr<storage::Statement> put = db_->Prepare(
      "INSERT OR REPLACE INTO lab_points (campaign_id, point_index, rig_id, result, finished) "
      "VALUES (?, ?, ?, ?, ?)");
  if (!put.ok()) return put.status();
  put->Bind(1, campaign_id).Bind(2, result.point_index()).Bind(3, result.rig_id())
      .BindBlob(4, blob.data(), blob.size()).Bind(5, result.stats_size() > 0 ? 1 : 0);
  CONELAB_RETURN_IF_ERROR(put->Run());
  CONELAB_RETURN_IF_ERROR(PutAxisResults(campaign_id, result));
  return PutStats(campaign_id, result);
}

Status LabStore::PutAxisResults(const std::string& campaign_id, const v1::PointResult& result) {
  StatusOr<storage::Statement> clear =
      db_->Prepare("DELETE FROM lab_axis_results WHERE campaign_id = ? AND point_index = ?");
  if (!clear.ok()) return clear.status();
  clear->Bind(1, campaign_id).Bind(2, result.point_index());
  CONELAB_RETURN_IF_ERROR(clear->Run());
  StatusOr<storage::Statement> axis = db_->Prepare(
      // Columns by name: a database that gained some by ALTER TABLE has them in another order.
      "INSERT INTO lab_axis_results (campaign_id, point_index, rig_id, motion, freq_hz, freq_x_hz, freq_y_hz, "
      "cone_angle_deg, axis, replicate, axis_freq_hz, sensitivity_db, phase_deg, relative_drift_pct_s, "
      "platform_amplitude_deg, sensor_amplitude_deg, residual_rms_deg, tracking_gain, sensitivity_u_db, "
      "phase_u_deg, relative_drift_u_pct_s, tilt_offset_deg, tilt_offset_u_deg, command_amplitude_deg, "
      "tracking_phase_deg, platform_drift_deg_s, sensor_drift_deg_s, sensitivity_expanded_u_db, sensitivity_k, "
      "phase_expanded_u_deg, phase_k, relative_drift_expanded_u_pct_s, relative_drift_k, "
      "tilt_offset_expanded_u_deg, tilt_offset_k) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, "
      "?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)");
  if (!axis.ok()) return axis.status();
  for (const v1::AxisResult& a : result.runs()) {
    axis->Reset();
    axis->Bind(1, campaign_id).Bind(2, result.point_index())
        .Bind(3, a.rig_id().empty() ? result.rig_id() : a.rig_id())
        .Bind(4, result.motion()).Bind(5, result.freq_hz()).Bind(6, result.freq_x_hz())
        .Bind(7, result.freq_y_hz()).Bind(8, result.cone_angle_deg()).Bind(9, a.axis())
        .Bind(10, a.replicate()).Bind(11, a.freq_hz()).Bind(12, a.sensitivity_db())
        .Bind(13, a.phase_deg()).Bind(14, a.relative_drift_pct_s())
        .Bind(15, a.platform_amplitude_deg()).Bind(16, a.sensor_amplitude_deg())
        .Bind(17, a.residual_rms_deg()).Bind(18, a.tracking_gain()).Bind(19, a.sensitivity_u_db())
        .Bind(20, a.phase_u_deg()).Bind(21, a.relative_drift_u_pct_s())
        .Bind(22, a.tilt_offset_deg()).Bind(23, a.tilt_offset_u_deg()).Bind(24, a.command_amplitude_deg())
        .Bind(25, a.tracking_phase_deg()).Bind(26, a.platform_drift_deg_s()).Bind(27, a.sensor_drift_deg_s());
    // kRunUncertaintyColumns, in their order.
    const std::array<double, 8> figures = storage::RunUncertaintyFigures(a.uncertainty());
    for (size_t k = 0; k < figures.size(); ++k) axis->Bind(static_cast<int>(28 + k), figures[k]);
    CONELAB_RETURN_IF_ERROR(axis->Run());
  }
  return Status::Ok();
}

Status LabStore::PutRigState(const std::string& rig_id, const std::string& state,
                             const std::string& reason) {
  std::lock_guard<std::mutex> lock(mutex_);
  StatusOr<storage::Statement> put =
      db_->Prepare("INSERT OR REPLACE INTO lab_rig_states (rig_id, admin_state, reason) VALUES (?, ?, ?)");
  if (!put.ok()) return put.status();
  put->Bind(1, rig_id).Bind(2, state).Bind(3, reason);
  return put->Run();
}

StatusOr<std::map<std::string, std::pair<std::string, std::string>>> LabStore::RigStates() {
  std::lock_guard<std::mutex> lock(mutex_);
  StatusOr<storage::Statement> select = db_->Prepare("SELECT rig_id, admin_state, reason FROM lab_rig_states");
  if (!select.ok()) return select.status();
  std::map<std::string, std::pair<std::string, std::string>> out;
  while (true) {
    StatusOr<bool> row = select->Step();
    if (!row.ok()) return row.status();
    if (!*row) break;
    out[select->ColumnText(0)] = {select->ColumnText(1), select->ColumnText(2)};
  }
  return out;
}

Status LabStore::PutHealthCheck(const HealthCheckRow& row) {
  std::lock_guard<std::mutex> lock(mutex_);
  StatusOr<storage::Statement> put = db_->Prepare(
      "INSERT INTO lab_health_checks VALUES (?, ?, ?, ?, ?, ?, ?, ?)");
  if (!put.ok()) return put.status();
  put->Bind(1, row.rig_id).Bind(2, row.unix_s).Bind(3, row.passed ? 1 : 0);
  for (int i = 0; i < 4; ++i) put->Bind(4 + i, row.values[static_cast<size_t>(i)]);
  put->Bind(8, row.note);
  return put->Run();
}

StatusOr<std::vector<HealthCheckRow>> LabStore::HealthChecks(const std::string& rig_id) {
  std::lock_guard<std::mutex> lock(mutex_);
  StatusOr<storage::Statement> select = db_->Prepare(
      "SELECT unix_s, passed, sensitivity_roll_db, sensitivity_pitch_db, phase_roll_deg, "
      "phase_pitch_deg, note FROM lab_health_checks WHERE rig_id = ? ORDER BY rowid");
  if (!select.ok()) return select.status();
  select->Bind(1, rig_id);
  std::vector<HealthCheckRow> out;
  while (true) {
    StatusOr<bool> row = select->Step();
    if (!row.ok()) return row.status();
    if (!*row) break;
    HealthCheckRow r;
    r.rig_id = rig_id;
    r.unix_s = select->ColumnDouble(0);
    r.passed = select->ColumnInt(1) != 0;
    for (int i = 0; i < 4; ++i) {
      // NULL: a quantity the check did not measure (stored from NaN).
      r.values[static_cast<size_t>(i)] = select->ColumnIsNull(2 + i) ? std::numeric_limits<double>::quiet_NaN()
                                                                      : select->ColumnDouble(2 + i);
    }
    r.note = select->ColumnText(6);
    out.push_back(std::move(r));
  }
  return out;
}

StatusOr<std::vector<v1::PointResult>> LabStore::Points(const std::string& campaign_id) {
  std::lock_guard<std::mutex> lock(mutex_);
  StatusOr<storage::Statement> select = db_->Prepare(
      "SELECT result FROM lab_points WHERE campaign_id = ? ORDER BY point_index");
  if (!select.ok()) return select.status();
  select->Bind(1, campaign_id);
  std::vector<v1::PointResult> out;
  while (true) {
    StatusOr<bool> row = select->Step();
    if (!row.ok()) return row.status();
    if (!*row) break;
    v1::PointResult p;
    if (!p.ParseFromString(select->ColumnBlob(0))) {
      return Status(StatusCode::kDataLoss, "a stored point of " + campaign_id + " does not parse");
    }
    out.push_back(std::move(p));
  }
  return out;
}

}  // namespace conelab::lab
