#include "storage/campaign_store.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>

#include <google/protobuf/util/json_util.h>

#include "core/common/format.h"
#include "storage/trace_codec.h"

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
};

constexpr int kChunkSamples = kTraceChunkSamples;

std::string StateName(v1::CampaignState s) { return v1::CampaignState_Name(s); }
v1::CampaignState StateOf(const std::string& name) {
  v1::CampaignState s = v1::CAMPAIGN_STATE_UNSPECIFIED;
  v1::CampaignState_Parse(name, &s);
  return s;
}

std::string Join(const std::vector<std::string>& items) {
  std::string out;
  for (const std::string& s : items) out += (out.empty() ? "" : ",") + s;
  return out;
}

std::vector<std::string> Split(const std::string& text) {
  std::vector<std::string> out;
  size_t start = 0;
  while (start <= text.size()) {
    const size_t comma = text.find(',', start);
    out.push_back(text.substr(start, comma == std::string::npos ? std::string::npos : comma - start));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return out;
}

constexpr const char* kCampaignColumns =
    "campaign_id, rig_id, request_id, name, state, priority, pacing, submitter, submitted_unix_s, "
    "started_unix_s, finished_unix_s, runs_total, runs_done, message, spec";

v1::Campaign CampaignFromRow(const Statement& s) {
  v1::Campaign c;
  c.set_campaign_id(s.ColumnText(0));
  c.set_rig_id(s.ColumnText(1));
  c.set_request_id(s.ColumnText(2));
  c.set_name(s.ColumnText(3));
  c.set_state(StateOf(s.ColumnText(4)));
  c.set_priority(static_cast<int>(s.ColumnInt(5)));
  v1::Pacing pacing = v1::PACING_UNSPECIFIED;
  v1::Pacing_Parse(s.ColumnText(6), &pacing);
  c.set_pacing(pacing);
  c.set_submitter(s.ColumnText(7));
  c.set_submitted_unix_s(s.ColumnDouble(8));
  c.set_started_unix_s(s.ColumnDouble(9));
  c.set_finished_unix_s(s.ColumnDouble(10));
  c.set_runs_total(static_cast<int>(s.ColumnInt(11)));
  c.set_runs_done(static_cast<int>(s.ColumnInt(12)));
  c.set_message(s.ColumnText(13));
  c.mutable_spec()->ParseFromString(s.ColumnBlob(14));
  return c;
}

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

StatusOr<std::unique_ptr<CampaignStore>> CampaignStore::Open(const std::string& path,
                                                              const std::string& vfs) {
  std::unique_ptr<CampaignStore> store(new CampaignStore());
  store->path_ = path;
  StatusOr<std::unique_ptr<Database>> writer = Database::Open(path, vfs);
  if (!writer.ok()) return writer.status();
  store->writer_db_ = std::move(*writer);
  CONELAB_RETURN_IF_ERROR(Migrate(store->writer_db_.get()));
  StatusOr<std::unique_ptr<Database>> reader = Database::Open(path, vfs);
  if (!reader.ok()) return reader.status();
  store->reader_db_ = std::move(*reader);
  store->writer_ = std::thread([s = store.get()] { s->WriterLoop(); });
  return store;
}

CampaignStore::~CampaignStore() {
  {
    std::lock_guard<std::mutex> lock(queue_mutex_);
    stopping_ = true;
  }
  queue_cv_.notify_all();
  if (writer_.joinable()) writer_.join();
}

Status CampaignStore::Write(std::function<Status(Database*)> task, bool durable) {
  std::future<Status> done;
  {
    std::lock_guard<std::mutex> lock(queue_mutex_);
    if (stopping_) return Status(StatusCode::kUnavailable, "store is closing");
    queue_.push_back({std::move(task), {}, durable});
    done = queue_.back().done.get_future();
  }
  queue_cv_.notify_one();
  return done.get();
}

void CampaignStore::WriteAsync(std::function<Status(Database*)> task) {
  {
    std::lock_guard<std::mutex> lock(queue_mutex_);
    if (stopping_) return;
    Task t{std::move(task), {}, /*durable=*/false};
    t.async = true;
    queue_.push_back(std::move(t));
  }
  queue_cv_.notify_one();
}

Status CampaignStore::TakeAsyncError() {
  std::lock_guard<std::mutex> lock(queue_mutex_);
  Status error = async_error_;
  async_error_ = Status::Ok();
  return error;
}

// Drains the queue in batches: one transaction per batch, a savepoint per task so a failing task
// rolls back alone.
void CampaignStore::WriterLoop() {
  Database* db = writer_db_.get();
  while (true) {
    std::deque<Task> batch;
    {
      std::unique_lock<std::mutex> lock(queue_mutex_);
      queue_cv_.wait(lock, [&] { return stopping_ || !queue_.empty(); });
      if (queue_.empty() && stopping_) return;
      batch.swap(queue_);
    }
    bool durable = false;
    for (const Task& task : batch) durable = durable || task.durable;
    if (durable) (void)db->Execute("PRAGMA synchronous=FULL");
    Transaction transaction(db);
    Status begin = transaction.Begin();
    std::vector<Status> results;
    for (Task& task : batch) {
      if (!begin.ok()) {
        results.push_back(begin);
        continue;
      }
      Status s = db->Execute("SAVEPOINT task");
      if (s.ok()) {
        // Nothing leaves the writer thread: a task that throws (memory exhausted) fails alone.
        try {
          s = task.run(db);
        } catch (const std::exception& e) {
          s = Internal(std::string("store write failed: ") + e.what());
        }
      }
      if (s.ok()) {
        s = db->Execute("RELEASE task");
      } else {
        (void)db->Execute("ROLLBACK TO task");
        (void)db->Execute("RELEASE task");
      }
      results.push_back(s);
    }
    Status commit = begin.ok() ? transaction.Commit() : begin;
    if (durable) (void)db->Execute("PRAGMA synchronous=NORMAL");
    for (size_t i = 0; i < batch.size(); ++i) {
      const Status result = commit.ok() ? results[i] : commit;
      if (batch[i].async) {
        std::lock_guard<std::mutex> lock(queue_mutex_);
        if (!result.ok() && async_error_.ok()) async_error_ = result;
      } else {
        batch[i].done.set_value(result);
      }
    }
  }
}

Status CampaignStore::InsertCampaign(const v1::Campaign& c) {
  return Write([c](Database* db) -> Status {
    StatusOr<Statement> s = db->Prepare(
        "INSERT INTO campaigns (campaign_id, rig_id, request_id, name, state, priority, pacing, "
        "submitter, submitted_unix_s, runs_total, spec, spec_json) "
        "VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)");
    if (!s.ok()) return s.status();
    std::string spec;
    c.spec().SerializeToString(&spec);
    std::string json;
    (void)google::protobuf::util::MessageToJsonString(c.spec(), &json);
    s->Bind(1, c.campaign_id()).Bind(2, c.rig_id());
    if (c.request_id().empty()) {
      s->BindNull(3);
    } else {
      s->Bind(3, c.request_id());
    }
    s->Bind(4, c.name()).Bind(5, StateName(c.state())).Bind(6, c.priority())
        .Bind(7, v1::Pacing_Name(c.pacing())).Bind(8, c.submitter())
        .Bind(9, c.submitted_unix_s()).Bind(10, c.runs_total())
        .BindBlob(11, spec.data(), spec.size()).Bind(12, json);
    return s->Run();
  });
}

Status CampaignStore::UpdateCampaign(const v1::Campaign& c) {
  return Write([c](Database* db) -> Status {
    StatusOr<Statement> s = db->Prepare(
        "UPDATE campaigns SET state = ?, started_unix_s = ?, finished_unix_s = ?, runs_done = ?, "
        "message = ? WHERE campaign_id = ?");
    if (!s.ok()) return s.status();
    s->Bind(1, StateName(c.state())).Bind(2, c.started_unix_s()).Bind(3, c.finished_unix_s())
        .Bind(4, c.runs_done()).Bind(5, c.message()).Bind(6, c.campaign_id());
    CONELAB_RETURN_IF_ERROR(s->Run());
    if (db->Changes() != 1) return NotFound("campaign '" + c.campaign_id() + "' not found");
    return Status::Ok();
  });
}

Status CampaignStore::InsertRun(const RunRecord& run) {
  // By reference: Write returns only once the task ran, and a run's traces are megabytes.
  const Status stored = Write([&run](Database* db) -> Status {
    const v1::PointResult& p = run.point;
    StatusOr<Statement> point = db->Prepare(
        "INSERT OR IGNORE INTO points (campaign_id, point_index, motion, freq_hz, freq_x_hz, "
        "freq_y_hz, cone_angle_deg) VALUES (?, ?, ?, ?, ?, ?, ?)");
    if (!point.ok()) return point.status();
    point->Bind(1, run.campaign_id).Bind(2, p.point_index()).Bind(3, p.motion())
        .Bind(4, p.freq_hz()).Bind(5, p.freq_x_hz()).Bind(6, p.freq_y_hz())
        .Bind(7, p.cone_angle_deg());
    CONELAB_RETURN_IF_ERROR(point->Run());
    StatusOr<Statement> r = db->Prepare(
        "INSERT INTO runs (campaign_id, point_index, replicate, seed, simulated_s, "
        "finished_unix_s) VALUES (?, ?, ?, ?, ?, strftime('%s','now'))");
    if (!r.ok()) return r.status();
    r->Bind(1, run.campaign_id).Bind(2, p.point_index()).Bind(3, run.replicate)
        .Bind(4, static_cast<int64_t>(run.seed)).Bind(5, run.simulated_s);
    CONELAB_RETURN_IF_ERROR(r->Run());
    StatusOr<Statement> a = db->Prepare(
        "INSERT INTO axis_results VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)");
    if (!a.ok()) return a.status();
    for (const v1::AxisResult& x : run.axes) {
      a->Reset();
      a->Bind(1, run.campaign_id).Bind(2, p.point_index()).Bind(3, run.replicate).Bind(4, x.axis())
          .Bind(5, x.freq_hz()).Bind(6, x.platform_amplitude_deg()).Bind(7, x.sensor_amplitude_deg())
          .Bind(8, x.sensitivity_db()).Bind(9, x.phase_deg()).Bind(10, x.relative_drift_pct_s())
          .Bind(11, x.residual_rms_deg()).Bind(12, x.command_amplitude_deg())
          .Bind(13, x.tracking_gain()).Bind(14, x.tracking_phase_deg())
          .Bind(15, x.platform_drift_deg_s()).Bind(16, x.sensor_drift_deg_s());
      CONELAB_RETURN_IF_ERROR(a->Run());
    }
    // The chunks streamed while the run went on join it here, in the run's transaction — all
    // of them, or the run is not stored: a chunk whose write failed would leave it incomplete.
    int streamed = 0;
    for (const TraceData& trace : run.traces) {
      StatusOr<Statement> count = db->Prepare(
          "SELECT COUNT(*) FROM pending_trace_chunks WHERE campaign_id = ? AND point_index = ? "
          "AND replicate = ? AND stream = ? AND chunk_index < ?");
      if (!count.ok()) return count.status();
      count->Bind(1, run.campaign_id).Bind(2, p.point_index()).Bind(3, run.replicate)
          .Bind(4, trace.stream).Bind(5, trace.first_chunk);
      StatusOr<bool> row = count->Step();
      if (!row.ok()) return row.status();
      if (count->ColumnInt(0) != trace.first_chunk) {
        return Internal("the " + trace.stream + " trace streamed " +
                        std::to_string(count->ColumnInt(0)) + " of its " +
                        std::to_string(trace.first_chunk) + " chunks; the run is not stored");
      }
      streamed += trace.first_chunk;
    }
    {
      StatusOr<Statement> all = db->Prepare(
          "SELECT COUNT(*) FROM pending_trace_chunks WHERE campaign_id = ? AND point_index = ? "
          "AND replicate = ?");
      if (!all.ok()) return all.status();
      all->Bind(1, run.campaign_id).Bind(2, p.point_index()).Bind(3, run.replicate);
      StatusOr<bool> row = all->Step();
      if (!row.ok()) return row.status();
      if (all->ColumnInt(0) != streamed) {
        return Internal("the run has streamed chunks its traces do not account for");
      }
    }
    // A stored run is progress: the crash count starts again (quarantine is for crash loops).
    {
      StatusOr<Statement> progress = db->Prepare(
          "UPDATE campaigns SET crashes = 0 WHERE campaign_id = ? AND crashes > 0");
      if (!progress.ok()) return progress.status();
      progress->Bind(1, run.campaign_id);
      CONELAB_RETURN_IF_ERROR(progress->Run());
    }
    for (const char* sql : {"INSERT INTO trace_chunks SELECT * FROM pending_trace_chunks WHERE "
                            "campaign_id = ? AND point_index = ? AND replicate = ?",
                            "DELETE FROM pending_trace_chunks WHERE campaign_id = ? AND "
                            "point_index = ? AND replicate = ?"}) {
      StatusOr<Statement> move = db->Prepare(sql);
      if (!move.ok()) return move.status();
      move->Bind(1, run.campaign_id).Bind(2, p.point_index()).Bind(3, run.replicate);
      CONELAB_RETURN_IF_ERROR(move->Run());
    }
    StatusOr<Statement> t = db->Prepare("INSERT INTO trace_chunks VALUES (?, ?, ?, ?, ?, ?, ?, ?)");
    if (!t.ok()) return t.status();
    for (const TraceData& trace : run.traces) {
      const int columns = static_cast<int>(trace.columns.size());
      const int samples = trace.samples();
      for (int start = 0, chunk = trace.first_chunk; start < samples;
           start += kChunkSamples, ++chunk) {
        TraceChunk c;
        c.columns = columns;
        c.samples = std::min(kChunkSamples, samples - start);
        c.row_major.assign(trace.row_major.begin() + static_cast<long>(start) * columns,
                           trace.row_major.begin() + static_cast<long>(start + c.samples) * columns);
        const std::string blob = EncodeTraceChunk(c);
        t->Reset();
        t->Bind(1, run.campaign_id).Bind(2, p.point_index()).Bind(3, run.replicate)
            .Bind(4, trace.stream).Bind(5, chunk).Bind(6, Join(trace.columns)).Bind(7, c.samples)
            .BindBlob(8, blob.data(), blob.size());
        CONELAB_RETURN_IF_ERROR(t->Run());
      }
    }
    return Status::Ok();
  });
  // A failed chunk write is this run's failure (counted above) or none: either way it is spent.
  const Status streamed = TakeAsyncError();
  if (!stored.ok() && !streamed.ok()) return Status(stored.code(), stored.message() + " (" + streamed.message() + ")");
  return stored;
}

Status CampaignStore::InsertStatistics(const std::string& campaign_id, int point_index,
                                       const std::vector<v1::AxisStatistics>& stats) {
  return Write([=](Database* db) -> Status {
    StatusOr<Statement> s =
        db->Prepare("INSERT OR REPLACE INTO replicate_stats VALUES (?, ?, ?, ?, ?, ?, ?)");
    if (!s.ok()) return s.status();
    for (const v1::AxisStatistics& a : stats) {
      std::string blob;
      a.SerializeToString(&blob);
      s->Reset();
      s->Bind(1, campaign_id).Bind(2, point_index).Bind(3, a.axis()).Bind(4, a.replicates())
          .BindBlob(5, blob.data(), blob.size()).Bind(6, a.sensitivity_db())
          .Bind(7, a.sensitivity_db_std());
      CONELAB_RETURN_IF_ERROR(s->Run());
    }
    return Status::Ok();
  }, /*durable=*/false);  // derived from the runs: recomputable
}

void CampaignStore::QueueTraceChunk(const std::string& campaign_id, int point_index,
                                    int replicate, const std::string& stream, int chunk_index,
                                    const std::vector<std::string>& columns,
                                    std::vector<double> row_major) {
  WriteAsync([campaign_id, point_index, replicate, stream, chunk_index, names = Join(columns),
              width = static_cast<int>(columns.size()),
              rows = std::move(row_major)](Database* db) -> Status {
    TraceChunk c;
    c.columns = width;
    c.samples = width == 0 ? 0 : static_cast<int>(rows.size()) / width;
    c.row_major = rows;
    const std::string blob = EncodeTraceChunk(c);
    StatusOr<Statement> t =
        db->Prepare("INSERT OR REPLACE INTO pending_trace_chunks VALUES (?, ?, ?, ?, ?, ?, ?, ?)");
    if (!t.ok()) return t.status();
    t->Bind(1, campaign_id).Bind(2, point_index).Bind(3, replicate).Bind(4, stream)
        .Bind(5, chunk_index).Bind(6, names).Bind(7, c.samples)
        .BindBlob(8, blob.data(), blob.size());
    return t->Run();
  });
}

Status CampaignStore::DropPendingTraces() {
  (void)TakeAsyncError();
  return Write([](Database* db) { return db->Execute("DELETE FROM pending_trace_chunks"); },
               /*durable=*/false);
}

StatusOr<int> CampaignStore::RecordCrash(const std::string& campaign_id) {
  int crashes = 0;
  const Status s = Write([&](Database* db) -> Status {
    StatusOr<Statement> u =
        db->Prepare("UPDATE campaigns SET crashes = crashes + 1 WHERE campaign_id = ?");
    if (!u.ok()) return u.status();
    u->Bind(1, campaign_id);
    CONELAB_RETURN_IF_ERROR(u->Run());
    StatusOr<Statement> q = db->Prepare("SELECT crashes FROM campaigns WHERE campaign_id = ?");
    if (!q.ok()) return q.status();
    q->Bind(1, campaign_id);
    StatusOr<bool> row = q->Step();
    if (!row.ok()) return row.status();
    if (!*row) return NotFound("campaign '" + campaign_id + "' not found");
    crashes = static_cast<int>(q->ColumnInt(0));
    return Status::Ok();
  });
  if (!s.ok()) return s;
  return crashes;
}

StatusOr<std::string> CampaignStore::GetMeta(const std::string& key) {
  std::lock_guard<std::mutex> lock(reader_mutex_);
  StatusOr<Statement> q = reader_db_->Prepare("SELECT value FROM meta WHERE key = ?");
  if (!q.ok()) return q.status();
  q->Bind(1, key);
  StatusOr<bool> row = q->Step();
  if (!row.ok()) return row.status();
  return *row ? q->ColumnText(0) : std::string();
}

Status CampaignStore::SetMeta(const std::string& key, const std::string& value) {
  return Write([key, value](Database* db) -> Status {
    StatusOr<Statement> s = db->Prepare(value.empty() ? "DELETE FROM meta WHERE key = ?"
                                                      : "INSERT OR REPLACE INTO meta VALUES (?, ?)");
    if (!s.ok()) return s.status();
    s->Bind(1, key);
    if (!value.empty()) s->Bind(2, value);
    return s->Run();
  });
}

StatusOr<int> CampaignStore::RequeueRunning(const std::string& rig_id) {
  int requeued = 0;
  const Status s = Write([&](Database* db) -> Status {
    StatusOr<Statement> q = db->Prepare(
        "SELECT campaign_id, spec FROM campaigns WHERE rig_id = ? AND state = "
        "'CAMPAIGN_STATE_RUNNING'");
    if (!q.ok()) return q.status();
    q->Bind(1, rig_id);
    std::vector<std::pair<std::string, bool>> running;  // id, resume?
    while (true) {
      StatusOr<bool> row = q->Step();
      if (!row.ok()) return row.status();
      if (!*row) break;
      v1::CampaignSpec spec;
      const std::string blob = q->ColumnBlob(1);
      spec.ParseFromString(blob);
      running.emplace_back(q->ColumnText(0),
                           spec.on_interrupt() != v1::INTERRUPT_POLICY_MARK_INTERRUPTED);
    }
    for (const auto& [id, resume] : running) {
      StatusOr<Statement> u = db->Prepare(
          resume ? "UPDATE campaigns SET state = 'CAMPAIGN_STATE_QUEUED' WHERE campaign_id = ?"
                 : "UPDATE campaigns SET state = 'CAMPAIGN_STATE_INTERRUPTED', finished_unix_s = "
                   "strftime('%s','now'), message = 'interrupted by a server crash or stop; "
                   "on_interrupt asks not to resume' WHERE campaign_id = ?");
      if (!u.ok()) return u.status();
      u->Bind(1, id);
      CONELAB_RETURN_IF_ERROR(u->Run());
      requeued += resume ? 1 : 0;
    }
    return Status::Ok();
  });
  if (!s.ok()) return s;
  return requeued;
}

Status CampaignStore::Ping() {
  return Write([](Database* db) {
    return db->Execute("UPDATE meta SET value = value WHERE key = 'schema_version'");
  });
}

StatusOr<int> CampaignStore::CountActive(const std::string& rig_id, const std::string& submitter) {
  std::lock_guard<std::mutex> lock(reader_mutex_);
  StatusOr<Statement> q = reader_db_->Prepare(
      "SELECT COUNT(*) FROM campaigns WHERE rig_id = ? AND submitter = ? AND state IN "
      "('CAMPAIGN_STATE_QUEUED', 'CAMPAIGN_STATE_RUNNING')");
  if (!q.ok()) return q.status();
  q->Bind(1, rig_id).Bind(2, submitter);
  StatusOr<bool> row = q->Step();
  if (!row.ok()) return row.status();
  return static_cast<int>(q->ColumnInt(0));
}

StatusOr<v1::Campaign> CampaignStore::GetCampaign(const std::string& id) {
  std::lock_guard<std::mutex> lock(reader_mutex_);
  StatusOr<Statement> s = reader_db_->Prepare(std::string("SELECT ") + kCampaignColumns +
                                              " FROM campaigns WHERE campaign_id = ?");
  if (!s.ok()) return s.status();
  s->Bind(1, id);
  StatusOr<bool> row = s->Step();
  if (!row.ok()) return row.status();
  if (!*row) return NotFound("campaign '" + id + "' not found");
  return CampaignFromRow(*s);
}

StatusOr<std::optional<std::string>> CampaignStore::FindRequest(const std::string& rig_id,
                                                                const std::string& submitter,
                                                                const std::string& request_id) {
  std::lock_guard<std::mutex> lock(reader_mutex_);
  StatusOr<Statement> s = reader_db_->Prepare(
      "SELECT campaign_id FROM campaigns WHERE rig_id = ? AND submitter = ? AND request_id = ?");
  if (!s.ok()) return s.status();
  s->Bind(1, rig_id).Bind(2, submitter).Bind(3, request_id);
  StatusOr<bool> row = s->Step();
  if (!row.ok()) return row.status();
  if (!*row) return std::optional<std::string>();
  return std::optional<std::string>(s->ColumnText(0));
}

StatusOr<CampaignPage> CampaignStore::ListCampaigns(const CampaignQuery& r) {
  const int page = r.page_size <= 0 ? 50 : std::min(r.page_size, 1000);
  // The page token is the offset of the next page (opaque to clients): decimal digits only.
  long offset = 0;
  if (!r.page_token.empty()) {
    const std::string& token = r.page_token;
    // As the server writes them: no sign, no leading zero ("07" is not one it returned).
    const bool digits = token.size() <= 15 && (token.size() == 1 || token[0] != '0') &&
                        std::all_of(token.begin(), token.end(),
                                    [](char ch) { return ch >= '0' && ch <= '9'; });
    if (!digits) return InvalidArgument("page_token is not one this server returned");
    offset = std::stol(token);
  }
  for (const int state : r.states) {
    if (!v1::CampaignState_IsValid(state) || state == v1::CAMPAIGN_STATE_UNSPECIFIED) {
      return InvalidArgument("states: unknown campaign state " + std::to_string(state));
    }
  }
  if (r.name_contains.size() > 256) {
    return InvalidArgument("name_contains must be at most 256 bytes, got " +
                           std::to_string(r.name_contains.size()));
  }
  std::string sql = std::string("SELECT ") + kCampaignColumns + " FROM campaigns WHERE 1";
  if (!r.states.empty()) {
    sql += " AND state IN (";
    for (size_t i = 0; i < r.states.size(); ++i) sql += i ? ", ?" : "?";
    sql += ")";
  }
  if (!r.name_contains.empty()) sql += " AND instr(name, ?) > 0";
  sql += " ORDER BY submitted_unix_s DESC, campaign_id LIMIT ? OFFSET ?";
  std::lock_guard<std::mutex> lock(reader_mutex_);
  StatusOr<Statement> s = reader_db_->Prepare(sql);
  if (!s.ok()) return s.status();
  int k = 1;
  for (const int state : r.states) s->Bind(k++, StateName(static_cast<v1::CampaignState>(state)));
  if (!r.name_contains.empty()) s->Bind(k++, r.name_contains);
  s->Bind(k, page + 1);
  s->Bind(k + 1, static_cast<int64_t>(offset));
  CampaignPage out;
  size_t bytes = 0;
  while (true) {
    StatusOr<bool> row = s->Step();
    if (!row.ok()) return row.status();
    if (!*row) break;
    v1::Campaign c = CampaignFromRow(*s);
    c.clear_spec();  // lists stay small; GetCampaign has it
    // A page ends at `page` campaigns or before it would grow past max_page_bytes (but holds
    // at least one campaign): every default client can read it.
    const size_t size = c.ByteSizeLong() + 8;  // as a repeated field of the response
    const int held = static_cast<int>(out.campaigns.size());
    const bool full = held == page || (held > 0 && bytes + size > r.max_page_bytes);
    if (full) {
      out.next_page_token = std::to_string(offset + held);
      break;
    }
    bytes += size;
    out.campaigns.push_back(std::move(c));
  }
  return out;
}

StatusOr<std::vector<std::string>> CampaignStore::QueuedCampaigns(const std::string& rig_id) {
  std::lock_guard<std::mutex> lock(reader_mutex_);
  StatusOr<Statement> s = reader_db_->Prepare(
      "SELECT campaign_id FROM campaigns WHERE rig_id = ? AND state = 'CAMPAIGN_STATE_QUEUED' "
      "ORDER BY priority DESC, submitted_unix_s, rowid");
  if (!s.ok()) return s.status();
  s->Bind(1, rig_id);
  std::vector<std::string> out;
  while (true) {
    StatusOr<bool> row = s->Step();
    if (!row.ok()) return row.status();
    if (!*row) return out;
    out.push_back(s->ColumnText(0));
  }
}

StatusOr<std::set<std::pair<int, int>>> CampaignStore::FinishedRuns(const std::string& id) {
  std::lock_guard<std::mutex> lock(reader_mutex_);
  StatusOr<Statement> s =
      reader_db_->Prepare("SELECT point_index, replicate FROM runs WHERE campaign_id = ?");
  if (!s.ok()) return s.status();
  s->Bind(1, id);
  std::set<std::pair<int, int>> out;
  while (true) {
    StatusOr<bool> row = s->Step();
    if (!row.ok()) return row.status();
    if (!*row) return out;
    out.insert({static_cast<int>(s->ColumnInt(0)), static_cast<int>(s->ColumnInt(1))});
  }
}

StatusOr<v1::CampaignResults> CampaignStore::Results(const std::string& id) {
  StatusOr<v1::Campaign> campaign = GetCampaign(id);
  if (!campaign.ok()) return campaign.status();
  v1::CampaignResults out;
  out.set_campaign_id(id);
  out.set_rig_id(campaign->rig_id());
  out.set_state(campaign->state());
  std::lock_guard<std::mutex> lock(reader_mutex_);
  StatusOr<Statement> points = reader_db_->Prepare(
      "SELECT point_index, motion, freq_hz, freq_x_hz, freq_y_hz, cone_angle_deg FROM points "
      "WHERE campaign_id = ? ORDER BY point_index");
  if (!points.ok()) return points.status();
  points->Bind(1, id);
  std::map<int, int> slot;  // point_index -> position in out.points
  while (true) {
    StatusOr<bool> row = points->Step();
    if (!row.ok()) return row.status();
    if (!*row) break;
    v1::PointResult* p = out.add_points();
    p->set_point_index(static_cast<int>(points->ColumnInt(0)));
    p->set_motion(points->ColumnText(1));
    p->set_freq_hz(points->ColumnDouble(2));
    p->set_freq_x_hz(points->ColumnDouble(3));
    p->set_freq_y_hz(points->ColumnDouble(4));
    p->set_cone_angle_deg(points->ColumnDouble(5));
    // A swing's axis is in the campaign's spec (the points table predates it), as a local
    // sweep reports it.
    const int index = p->point_index();
    if (p->motion() == "turntable" && index >= 0 && index < campaign->spec().points_size()) {
      const v1::SwingAxis axis = campaign->spec().points(index).axis();
      if (axis == v1::SWING_AXIS_ROLL) p->set_swing_axis("roll");
      if (axis == v1::SWING_AXIS_PITCH) p->set_swing_axis("pitch");
    }
    slot[p->point_index()] = out.points_size() - 1;
  }
  StatusOr<Statement> axes = reader_db_->Prepare(
      "SELECT point_index, replicate, axis, freq_hz, platform_amplitude_deg, sensor_amplitude_deg, "
      "sensitivity_db, phase_deg, relative_drift_pct_s, residual_rms_deg, command_amplitude_deg, "
      "tracking_gain, tracking_phase_deg, platform_drift_deg_s, sensor_drift_deg_s "
      "FROM axis_results WHERE campaign_id = ? ORDER BY point_index, replicate, axis DESC");
  if (!axes.ok()) return axes.status();
  axes->Bind(1, id);
  while (true) {
    StatusOr<bool> row = axes->Step();
    if (!row.ok()) return row.status();
    if (!*row) break;
    const auto it = slot.find(static_cast<int>(axes->ColumnInt(0)));
    if (it == slot.end()) continue;
    v1::AxisResult* a = out.mutable_points(it->second)->add_runs();
    a->set_replicate(static_cast<int>(axes->ColumnInt(1)));
    a->set_axis(axes->ColumnText(2));
    a->set_freq_hz(axes->ColumnDouble(3));
    a->set_platform_amplitude_deg(axes->ColumnDouble(4));
    a->set_sensor_amplitude_deg(axes->ColumnDouble(5));
    a->set_sensitivity_db(axes->ColumnDouble(6));
    a->set_phase_deg(axes->ColumnDouble(7));
    a->set_relative_drift_pct_s(axes->ColumnDouble(8));
    a->set_residual_rms_deg(axes->ColumnDouble(9));
    a->set_command_amplitude_deg(axes->ColumnDouble(10));
    a->set_tracking_gain(axes->ColumnDouble(11));
    a->set_tracking_phase_deg(axes->ColumnDouble(12));
    a->set_platform_drift_deg_s(axes->ColumnDouble(13));
    a->set_sensor_drift_deg_s(axes->ColumnDouble(14));
  }
  StatusOr<Statement> stats = reader_db_->Prepare(
      "SELECT point_index, stats FROM replicate_stats WHERE campaign_id = ? "
      "ORDER BY point_index, axis DESC");
  if (!stats.ok()) return stats.status();
  stats->Bind(1, id);
  while (true) {
    StatusOr<bool> row = stats->Step();
    if (!row.ok()) return row.status();
    if (!*row) break;
    const auto it = slot.find(static_cast<int>(stats->ColumnInt(0)));
    if (it == slot.end()) continue;
    out.mutable_points(it->second)->add_stats()->ParseFromString(stats->ColumnBlob(1));
  }
  return out;
}

StatusOr<v1::PointTrace> CampaignStore::Trace(const TraceQuery& r) {
  const std::string stream = r.stream.empty() ? "platform" : r.stream;
  if (stream != "platform" && stream != "tilt") {
    return InvalidArgument("stream must be 'platform' or 'tilt', got " + QuoteForMessage(stream));
  }
  const int decimation = std::max(1, r.decimation);
  std::lock_guard<std::mutex> lock(reader_mutex_);
  {
    // A response is bounded: past kMaxTraceResponseBytes the caller is told the decimation
    // that fits, before anything is decoded.
    StatusOr<Statement> size = reader_db_->Prepare(
        "SELECT COALESCE(SUM(samples), 0), COALESCE(MAX(length(columns) - length(replace(columns, "
        "',', '')) + 1), 0) FROM trace_chunks WHERE campaign_id = ? AND point_index = ? AND "
        "replicate = ? AND stream = ?");
    if (!size.ok()) return size.status();
    size->Bind(1, r.campaign_id).Bind(2, r.point_index).Bind(3, r.replicate).Bind(4, stream);
    StatusOr<bool> row = size->Step();
    if (!row.ok()) return row.status();
    const int64_t samples = size->ColumnInt(0), columns = size->ColumnInt(1);
    const int64_t bytes = (samples / decimation + 1) * columns * 8;
    if (bytes > kMaxTraceResponseBytes) {
      const int64_t fits = (samples * columns * 8) / kMaxTraceResponseBytes + 1;
      return ResourceExhausted("the " + stream + " trace holds " + std::to_string(samples) +
                               " samples of " + std::to_string(columns) + " columns (" +
                               std::to_string(bytes >> 20) + " MiB at decimation " +
                               std::to_string(decimation) + "); ask for decimation " +
                               std::to_string(fits) + " or more");
    }
  }
  StatusOr<Statement> s = reader_db_->Prepare(
      "SELECT columns, data FROM trace_chunks WHERE campaign_id = ? AND point_index = ? AND "
      "replicate = ? AND stream = ? ORDER BY chunk_index");
  if (!s.ok()) return s.status();
  s->Bind(1, r.campaign_id).Bind(2, r.point_index).Bind(3, r.replicate).Bind(4, stream);
  v1::PointTrace out;
  out.set_stream(stream);
  long sample = 0;
  while (true) {
    StatusOr<bool> row = s->Step();
    if (!row.ok()) return row.status();
    if (!*row) break;
    if (out.columns_size() == 0) {
      for (const std::string& c : Split(s->ColumnText(0))) out.add_columns(c);
    }
    StatusOr<TraceChunk> chunk = DecodeTraceChunk(s->ColumnBlob(1));
    if (!chunk.ok()) return chunk.status();
    for (int i = 0; i < chunk->samples; ++i, ++sample) {
      if (sample % decimation != 0) continue;
      for (int c = 0; c < chunk->columns; ++c) {
        out.add_values(chunk->row_major[static_cast<size_t>(i) * static_cast<size_t>(chunk->columns) + static_cast<size_t>(c)]);
      }
      out.set_samples(out.samples() + 1);
    }
  }
  if (out.columns_size() == 0) {
    return NotFound("no " + stream + " trace for campaign '" + r.campaign_id + "' point " +
                    std::to_string(r.point_index) + " replicate " +
                    std::to_string(r.replicate));
  }
  return out;
}

}  // namespace conelab::storage
