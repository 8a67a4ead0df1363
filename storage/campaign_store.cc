#include "storage/campaign_store.h"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <map>
#include <stdexcept>
#include <tuple>

#include <google/protobuf/util/json_util.h>

#include "core/common/format.h"
#include "storage/campaign_rows.h"
#include "storage/public_views.h"
#include "storage/trace_codec.h"

namespace conelab::storage {

using rows::Join;
using rows::StateName;

namespace {

constexpr int kChunkSamples = kTraceChunkSamples;

// The columns of kStatsColumns, one placeholder each.
constexpr const char* kStatsPlaceholders =
    ", ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?";
static_assert(kStatsColumnCount == 25, "kStatsPlaceholders has a ? for each column");

// One replicate_stats row: the statistics as protobuf (`blob`) and every figure as its column.
StatusOr<Statement> PrepareStatsRow(Database* db) {
  return db->Prepare(std::string("INSERT OR REPLACE INTO replicate_stats (campaign_id, point_index, axis, "
                                 "replicates, stats, ") +
                     kStatsColumns + ") VALUES (?, ?, ?, ?, ?" + kStatsPlaceholders + ")");
}

Status PutStatsRow(Statement* s, const std::string& campaign_id, int64_t point_index, const v1::AxisStatistics& a,
                   const std::string& blob) {
  s->Reset();
  s->Bind(1, campaign_id).Bind(2, point_index).Bind(3, a.axis()).Bind(4, a.replicates())
      .BindBlob(5, blob.data(), blob.size());
  const std::array<double, kStatsColumnCount> figures = StatsFigures(a);
  for (int k = 0; k < kStatsColumnCount; ++k) s->Bind(6 + k, figures[static_cast<size_t>(k)]);
  return s->Run();
}

// Statistics stored before schema 6 (or 7) have their figures only in the blob: their rows
// written again with the columns, once, at open.
Status FillStatsColumns(Database* db) {
  std::vector<std::tuple<std::string, int64_t, std::string>> rows;
  {
    StatusOr<Statement> q =
        db->Prepare("SELECT campaign_id, point_index, stats FROM replicate_stats WHERE phase_deg IS NULL OR "
                    "tracking_gain IS NULL");
    if (!q.ok()) return q.status();
    while (true) {
      StatusOr<bool> row = q->Step();
      if (!row.ok()) return row.status();
      if (!*row) break;
      rows.emplace_back(q->ColumnText(0), q->ColumnInt(1), q->ColumnBlob(2));
    }
  }
  if (rows.empty()) return Status::Ok();
  Transaction t(db);
  CONELAB_RETURN_IF_ERROR(t.Begin());
  StatusOr<Statement> put = PrepareStatsRow(db);
  if (!put.ok()) return put.status();
  for (const auto& [campaign_id, point_index, blob] : rows) {
    v1::AxisStatistics a;
    if (!a.ParseFromString(blob)) continue;  // left NULL: GetCampaignResults reports the blob itself
    CONELAB_RETURN_IF_ERROR(PutStatsRow(&*put, campaign_id, point_index, a, blob));
  }
  return t.Commit();
}

// Runs stored before schema 7 have their expanded uncertainties and coverage factors only in
// their budget blob: the columns filled from it, once, at open.
Status FillRunUncertaintyColumns(Database* db) {
  std::vector<std::tuple<int64_t, std::string>> rows;
  {
    StatusOr<Statement> q = db->Prepare(
        "SELECT rowid, uncertainty FROM axis_results WHERE sensitivity_k IS NULL AND uncertainty IS NOT NULL");
    if (!q.ok()) return q.status();
    while (true) {
      StatusOr<bool> row = q->Step();
      if (!row.ok()) return row.status();
      if (!*row) break;
      rows.emplace_back(q->ColumnInt(0), q->ColumnBlob(1));
    }
  }
  if (rows.empty()) return Status::Ok();
  Transaction t(db);
  CONELAB_RETURN_IF_ERROR(t.Begin());
  std::string sql = "UPDATE axis_results SET ";
  for (size_t k = 0; k < kRunUncertaintyColumns.size(); ++k) {
    sql += std::string(k ? ", " : "") + kRunUncertaintyColumns[k] + " = ?" + std::to_string(k + 1);
  }
  sql += " WHERE rowid = ?" + std::to_string(kRunUncertaintyColumns.size() + 1);
  StatusOr<Statement> put = db->Prepare(sql);
  if (!put.ok()) return put.status();
  for (const auto& [rowid, blob] : rows) {
    v1::UncertaintyBudget b;
    if (!b.ParseFromString(blob)) continue;  // left NULL: the results report the blob itself
    put->Reset();
    const std::array<double, 8> figures = RunUncertaintyFigures(b);
    for (size_t k = 0; k < figures.size(); ++k) put->Bind(static_cast<int>(k + 1), figures[k]);
    put->Bind(static_cast<int>(figures.size() + 1), rowid);
    CONELAB_RETURN_IF_ERROR(put->Run());
  }
  return t.Commit();
}

}  // namespace

StatusOr<std::unique_ptr<CampaignStore>> CampaignStore::Open(const std::string& path,
                                                              const std::string& vfs) {
  std::unique_ptr<CampaignStore> store(new CampaignStore());
  store->path_ = path;
  StatusOr<std::unique_ptr<Database>> writer = Database::Open(path, vfs);
  if (!writer.ok()) return writer.status();
  store->writer_db_ = std::move(*writer);
  CONELAB_RETURN_IF_ERROR(Migrate(store->writer_db_.get()));
  CONELAB_RETURN_IF_ERROR(FillStatsColumns(store->writer_db_.get()));
  CONELAB_RETURN_IF_ERROR(FillRunUncertaintyColumns(store->writer_db_.get()));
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
        "submitter, submitted_unix_s, runs_total, spec, spec_json, device_serial) "
        "VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)");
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
    if (c.device_serial().empty()) {
      s->BindNull(13);
    } else {
      s->Bind(13, c.device_serial());
    }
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

namespace {

// A run's rows: its point (once per point), the run, and its axes' results.
Status InsertRunRows(Database* db, const RunRecord& run) {
  const v1::PointResult& p = run.point;
  StatusOr<Statement> point = db->Prepare(
      "INSERT OR IGNORE INTO points (campaign_id, point_index, motion, freq_hz, freq_x_hz, "
      "freq_y_hz, cone_angle_deg, settle_s, window_s, filter_time_constant_s) "
      "VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?)");
  if (!point.ok()) return point.status();
  point->Bind(1, run.campaign_id).Bind(2, p.point_index()).Bind(3, p.motion())
      .Bind(4, p.freq_hz()).Bind(5, p.freq_x_hz()).Bind(6, p.freq_y_hz())
      .Bind(7, p.cone_angle_deg()).Bind(8, p.settle_s()).Bind(9, p.window_s())
      .Bind(10, p.filter_time_constant_s());
  CONELAB_RETURN_IF_ERROR(point->Run());
  StatusOr<Statement> r = db->Prepare(
      "INSERT INTO runs (campaign_id, point_index, replicate, seed, simulated_s, "
      "finished_unix_s) VALUES (?, ?, ?, ?, ?, strftime('%s','now'))");
  if (!r.ok()) return r.status();
  r->Bind(1, run.campaign_id).Bind(2, p.point_index()).Bind(3, run.replicate)
      .Bind(4, static_cast<int64_t>(run.seed)).Bind(5, run.simulated_s);
  CONELAB_RETURN_IF_ERROR(r->Run());
  StatusOr<Statement> a = db->Prepare(
      "INSERT INTO axis_results VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, "
      "?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)");
  if (!a.ok()) return a.status();
  for (const v1::AxisResult& x : run.axes) {
    const std::string budget = x.uncertainty().SerializeAsString();
    a->Reset();
    a->Bind(1, run.campaign_id).Bind(2, p.point_index()).Bind(3, run.replicate).Bind(4, x.axis())
        .Bind(5, x.freq_hz()).Bind(6, x.platform_amplitude_deg()).Bind(7, x.sensor_amplitude_deg())
        .Bind(8, x.sensitivity_db()).Bind(9, x.phase_deg()).Bind(10, x.relative_drift_pct_s())
        .Bind(11, x.residual_rms_deg()).Bind(12, x.command_amplitude_deg())
        .Bind(13, x.tracking_gain()).Bind(14, x.tracking_phase_deg())
        .Bind(15, x.platform_drift_deg_s()).Bind(16, x.sensor_drift_deg_s())
        .Bind(17, x.sensitivity_u_db()).Bind(18, x.phase_u_deg())
        .Bind(19, x.relative_drift_u_pct_s()).Bind(20, x.tilt_offset_deg())
        .Bind(21, x.tilt_offset_u_deg()).BindBlob(22, budget.data(), budget.size());
    // Schema 7's columns: kRunUncertaintyColumns, in their order.
    const std::array<double, 8> figures = RunUncertaintyFigures(x.uncertainty());
    for (size_t k = 0; k < figures.size(); ++k) a->Bind(static_cast<int>(23 + k), figures[k]);
    CONELAB_RETURN_IF_ERROR(a->Run());
  }
  return Status::Ok();
}

// The chunks streamed while the run went on join it, in the run's transaction — all of them, or
// the run is not stored: a chunk whose write failed would leave it incomplete.
Status AdoptStreamedChunks(Database* db, const RunRecord& run) {
  const int point_index = run.point.point_index();
  int streamed = 0;
  for (const TraceData& trace : run.traces) {
    StatusOr<Statement> count = db->Prepare(
        "SELECT COUNT(*) FROM pending_trace_chunks WHERE campaign_id = ? AND point_index = ? "
        "AND replicate = ? AND stream = ? AND chunk_index < ?");
    if (!count.ok()) return count.status();
    count->Bind(1, run.campaign_id).Bind(2, point_index).Bind(3, run.replicate)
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
  StatusOr<Statement> all = db->Prepare(
      "SELECT COUNT(*) FROM pending_trace_chunks WHERE campaign_id = ? AND point_index = ? "
      "AND replicate = ?");
  if (!all.ok()) return all.status();
  all->Bind(1, run.campaign_id).Bind(2, point_index).Bind(3, run.replicate);
  StatusOr<bool> row = all->Step();
  if (!row.ok()) return row.status();
  if (all->ColumnInt(0) != streamed) {
    return Internal("the run has streamed chunks its traces do not account for");
  }
  for (const char* sql : {"INSERT INTO trace_chunks SELECT * FROM pending_trace_chunks WHERE "
                          "campaign_id = ? AND point_index = ? AND replicate = ?",
                          "DELETE FROM pending_trace_chunks WHERE campaign_id = ? AND "
                          "point_index = ? AND replicate = ?"}) {
    StatusOr<Statement> move = db->Prepare(sql);
    if (!move.ok()) return move.status();
    move->Bind(1, run.campaign_id).Bind(2, point_index).Bind(3, run.replicate);
    CONELAB_RETURN_IF_ERROR(move->Run());
  }
  return Status::Ok();
}

// The traces' samples not streamed yet (after each trace's first_chunk), as chunks.
Status InsertLastChunks(Database* db, const RunRecord& run) {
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
      t->Bind(1, run.campaign_id).Bind(2, run.point.point_index()).Bind(3, run.replicate)
          .Bind(4, trace.stream).Bind(5, chunk).Bind(6, Join(trace.columns)).Bind(7, c.samples)
          .BindBlob(8, blob.data(), blob.size());
      CONELAB_RETURN_IF_ERROR(t->Run());
    }
  }
  return Status::Ok();
}

}  // namespace

Status CampaignStore::InsertRun(const RunRecord& run) {
  // By reference: Write returns only once the task ran, and a run's traces are megabytes.
  const Status stored = Write([&run](Database* db) -> Status {
    CONELAB_RETURN_IF_ERROR(InsertRunRows(db, run));
    CONELAB_RETURN_IF_ERROR(AdoptStreamedChunks(db, run));
    // A stored run is progress: the crash count starts again (quarantine is for crash loops).
    StatusOr<Statement> progress =
        db->Prepare("UPDATE campaigns SET crashes = 0 WHERE campaign_id = ? AND crashes > 0");
    if (!progress.ok()) return progress.status();
    progress->Bind(1, run.campaign_id);
    CONELAB_RETURN_IF_ERROR(progress->Run());
    return InsertLastChunks(db, run);
  });
  // A failed chunk write is this run's failure (counted above) or none: either way it is spent.
  const Status streamed = TakeAsyncError();
  if (!stored.ok() && !streamed.ok()) return Status(stored.code(), stored.message() + " (" + streamed.message() + ")");
  return stored;
}

Status CampaignStore::InsertStatistics(const std::string& campaign_id, int point_index,
                                       const std::vector<v1::AxisStatistics>& stats) {
  return Write([=](Database* db) -> Status {
    StatusOr<Statement> s = PrepareStatsRow(db);
    if (!s.ok()) return s.status();
    for (const v1::AxisStatistics& a : stats) {
      CONELAB_RETURN_IF_ERROR(PutStatsRow(&*s, campaign_id, point_index, a, a.SerializeAsString()));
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

}  // namespace conelab::storage
