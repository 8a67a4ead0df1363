// The rig server's SQLite store: campaigns (spec, state, timestamps, submitter, rig), points and
// their runs, per-axis results, replicate statistics, and traces as compressed columnar chunks
// (storage/trace_codec.h). Versioned schema with migrations (schema_version in the meta table).
// The public view `point_results` is the documented interface for dashboards (docs/sql.md).
//
// Threads: all writes go through one writer thread (StoreWriter) that owns the write connection
// and batches queued writes into transactions; reads use a separate connection (WAL lets them run
// concurrently with the writer) behind a mutex. Every method is thread-safe.
#pragma once

#include <condition_variable>
#include <deque>
#include <functional>
#include <future>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "conelab/v1/rig_service.pb.h"
#include "core/common/status.h"
#include "storage/sqlite.h"

namespace conelab::storage {

inline constexpr int kSchemaVersion = 7;
inline constexpr int kTraceChunkSamples = 4096;
// The largest GetPointTrace answer (the values alone); larger traces need a decimation.
inline constexpr int64_t kMaxTraceResponseBytes = 16 << 20;


// Applies the migrations the database lacks, in order, up to `target_version` (tests stop at an
// older schema to check the migrations after it). FAILED_PRECONDITION for a database newer than
// this program.
Status Migrate(Database* db, int target_version = kSchemaVersion);

// One recorded stream of a run: named columns and row-major samples.
struct TraceData {
  std::string stream;                // "platform" | "tilt"
  std::vector<std::string> columns;
  std::vector<double> row_major;
  // The chunks before this one were streamed while the run went on (QueueTraceChunk): these
  // samples start at chunk `first_chunk`.
  int first_chunk = 0;
  int samples() const { return columns.empty() ? 0 : static_cast<int>(row_major.size() / columns.size()); }
};

// A finished run of a point, written atomically with its traces.
struct RunRecord {
  std::string campaign_id;
  v1::PointResult point;             // point header (index, motion, frequencies, angle)
  int replicate = 0;
  uint64_t seed = 0;
  double simulated_s = 0.0;
  std::vector<v1::AxisResult> axes;
  std::vector<TraceData> traces;
};

// Which campaigns a list holds, and how much of them.
struct CampaignQuery {
  std::vector<int> states;  // v1::CampaignState values; empty: every state
  std::string name_contains;
  std::string campaign_id_prefix;  // empty: any id
  std::string submitter;      // empty: anybody's
  std::string device_serial;  // empty: any
  std::string device;         // the spec's device profile (empty in a spec: bw-vg500); empty: any
  double submitted_after_unix_s = 0.0;   // 0: unbounded
  double submitted_before_unix_s = 0.0;  // 0: unbounded
  int page_size = 0;  // 0: 50; at most 1000
  std::string page_token;  // "" or a next_page_token this store returned
  size_t max_page_bytes = 1 << 20;
};
struct CampaignPage {
  std::vector<v1::Campaign> campaigns;  // without their specs (GetCampaign has them)
  std::string next_page_token;  // "" on the last page
};

// One run's trace.
struct TraceQuery {
  std::string campaign_id;
  int point_index = 0;
  int replicate = 0;
  std::string stream;  // "platform" (default) or "tilt"
  int decimation = 1;  // every Nth sample
};

class CampaignStore {
 public:
  // `vfs`: an SQLite VFS name (storage/fault_vfs.h in tests); empty = the default.
  static StatusOr<std::unique_ptr<CampaignStore>> Open(const std::string& path,
                                                       const std::string& vfs = "");
  ~CampaignStore();

  // ---- Writes (queued to the writer thread; each returns once durable in a transaction). ----
  // ALREADY_EXISTS when (rig_id, submitter, request_id) is taken.
  Status InsertCampaign(const v1::Campaign& campaign);
  // Updates state, times, progress and message.
  Status UpdateCampaign(const v1::Campaign& campaign);
  // The run with its results, the trace chunks streamed for it (QueueTraceChunk) and the rest of
  // its traces, in one transaction.
  Status InsertRun(const RunRecord& run);
  // Streams one chunk (kTraceChunkSamples samples, row-major) of the run in progress without
  // waiting: encoded and written by the writer thread, kept apart until InsertRun takes it into
  // the run. A failed write is kept and returned by the run's InsertRun.
  void QueueTraceChunk(const std::string& campaign_id, int point_index, int replicate,
                       const std::string& stream, int chunk_index,
                       const std::vector<std::string>& columns, std::vector<double> row_major);
  // Drops the chunks streamed for unfinished runs (at start-up: those runs run again).
  Status DropPendingTraces();
  // The server died of a fatal error while `campaign_id` ran: counts it; returns the count.
  StatusOr<int> RecordCrash(const std::string& campaign_id);
  // Small durable rig state (the latched fault): "" when absent.
  StatusOr<std::string> GetMeta(const std::string& key);
  Status SetMeta(const std::string& key, const std::string& value);  // "" deletes
  Status InsertStatistics(const std::string& campaign_id, int point_index,
                          const std::vector<v1::AxisStatistics>& stats);
  // At start-up: campaigns left running by a crash or stop go back to the queue (they resume at
  // their first unfinished run), or end INTERRUPTED when their spec's on_interrupt asks so.
  // Returns how many were requeued.
  StatusOr<int> RequeueRunning(const std::string& rig_id);
  // A durable no-op write: OK once the database takes writes again.
  Status Ping();

  // ---- Reads. ----
  StatusOr<v1::Campaign> GetCampaign(const std::string& campaign_id);
  // Campaigns of `submitter` queued or running on the rig.
  StatusOr<int> CountActive(const std::string& rig_id, const std::string& submitter);
  // The campaign `submitter` created with `request_id` on the rig, if any.
  StatusOr<std::optional<std::string>> FindRequest(const std::string& rig_id,
                                                   const std::string& submitter,
                                                   const std::string& request_id);
  // A page of campaigns, newest first, at most query.max_page_bytes serialized (at least one
  // campaign). INVALID_ARGUMENT for a page token this store did not make, unknown states.
  StatusOr<CampaignPage> ListCampaigns(const CampaignQuery& query);
  // Queued campaigns of a rig in run order: priority (high first), then submission time.
  StatusOr<std::vector<std::string>> QueuedCampaigns(const std::string& rig_id);
  // (point_index, replicate) of the runs already stored.
  StatusOr<std::set<std::pair<int, int>>> FinishedRuns(const std::string& campaign_id);
  StatusOr<v1::CampaignResults> Results(const std::string& campaign_id);
  // RESOURCE_EXHAUSTED, naming the decimation that fits, for an answer over
  // kMaxTraceResponseBytes.
  StatusOr<v1::PointTrace> Trace(const TraceQuery& query);

  const std::string& path() const { return path_; }

 private:
  CampaignStore() = default;
  // Runs `task` on the writer thread inside a (batched) transaction. A durable task's batch
  // commits with synchronous=FULL (acknowledged state transitions survive a power cut); others
  // with NORMAL (durable against a crash of the process).
  Status Write(std::function<Status(Database*)> task, bool durable = true);
  // Queues `task` without waiting (not durable); its error is kept for TakeAsyncError.
  void WriteAsync(std::function<Status(Database*)> task);
  Status TakeAsyncError();
  void WriterLoop();

  std::string path_;
  std::unique_ptr<Database> writer_db_;
  std::unique_ptr<Database> reader_db_;
  std::mutex reader_mutex_;

  struct Task {
    std::function<Status(Database*)> run;
    std::promise<Status> done;
    bool durable = true;
    bool async = false;  // nobody waits: its error goes to async_error_
  };
  std::mutex queue_mutex_;
  std::condition_variable queue_cv_;
  std::deque<Task> queue_;
  bool stopping_ = false;
  Status async_error_ = Status::Ok();  // guarded by queue_mutex_
  std::thread writer_;
};

}  // namespace conelab::storage
