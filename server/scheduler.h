// The rig's campaign scheduler: a persistent queue (in the store) and one executor thread that
// runs one campaign on the platform at a time, highest priority first, then in submission order.
// Each run of a point goes through the digital twin (rig/twin/simulation.h); its samples stream live
// on DDS, its results and traces go to the store atomically, and watchers get progress events.
// Pacing: `realtime` keeps the rig's clock on the wall clock (as a physical rig), `fast` runs as
// fast as the simulation goes.
//
// Stops: Cancel ramps the running point home and keeps the finished runs; Stop (server shutdown)
// ramps home too and leaves the campaign queued, to resume at its first unfinished run.
// Thread-safe.
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <thread>

#include "conelab/v1/rig_service.pb.h"
#include "rig/campaign.h"
#include "rig/rig.h"
#include "server/campaign_events.h"
#include "server/dds_publisher.h"
#include "server/realtime_pacer.h"
#include "server/run_recorder.h"
#include "storage/campaign_store.h"

namespace conelab::server {

struct SchedulerOptions {
  std::string rig_id;
  v1::Pacing default_pacing = v1::PACING_REALTIME;
  int trace_decimation = 10;     // platform trace: every Nth servo cycle
  int dds_decimation = 1;        // pose/legs on DDS in realtime pacing: every Nth servo cycle
  int fast_dds_decimation = 10;  // ... in fast pacing (hundreds of times real time)
  bool publish_raw_imu = false;  // raw accelerometer/gyro samples on conelab_imu
  int realtime_priority = 40;  // SCHED_FIFO priority of realtime campaigns' servo loop; 0 = off
  // The rig's safety bounds (RigConfig.safety); bounds.servo_rate_hz is the rig's.
  rig::RigBounds bounds;
  // The crash journal (server/crash_journal.h): "" = none.
  std::string crash_journal;
  // The longest a submission's plan check may take [s].
  double plan_budget_s = 60.0;
};

// Who submits: the token's name, whether it is an admin (the top of the priority range, no queue
// limit), and how many campaigns it may have queued or running (0: no limit).
struct Submitter {
  std::string name;
  bool admin = false;
  int max_active = 0;
};

// Priorities a campaign may ask for; above kMaxOperatorPriority needs the admin role.
inline constexpr int kMinPriority = -100;
inline constexpr int kMaxPriority = 100;
inline constexpr int kMaxOperatorPriority = 50;

class Scheduler {
 public:
  // `rig` is the backend every campaign runs on; it outlives the scheduler.
  Scheduler(SchedulerOptions options, rig::Rig* rig, storage::CampaignStore* store,
            DdsPublisher* dds);
  ~Scheduler();

  // Starts the executor (after re-queueing campaigns a previous stop left running).
  Status Start();
  // Ramps the running point home, leaves its campaign queued, joins the executor.
  void Stop();

  // Validates and queues. INVALID_ARGUMENT / OUT_OF_RANGE name the field; nothing is stored on
  // error. A request_id the submitter used before returns its campaign with created = false if
  // the campaign is the same, ALREADY_EXISTS if it is not (request ids are per submitter).
  // RESOURCE_EXHAUSTED when the submitter already has `max_active` campaigns queued or running;
  // admission is atomic (concurrent submissions never pass the limit together).
  // PERMISSION_DENIED for a priority above kMaxOperatorPriority from a non-admin.
  // Plans run one per submitter and one per core at a time (one submitter's hostile campaigns
  // queue behind each other and hold one slot, others' plans take the free ones), stop when `client_gone` turns true (CANCELLED), and may take at most
  // options().plan_budget_s (RESOURCE_EXHAUSTED: split the campaign).
  StatusOr<v1::SubmitCampaignResponse> Submit(const v1::SubmitCampaignRequest& request,
                                              const Submitter& who,
                                              const std::function<bool()>& client_gone = nullptr);
  // Waits for a running campaign's point to ramp home, until `deadline` at most
  // (DEADLINE_EXCEEDED then: the cancellation goes on).
  StatusOr<v1::Campaign> Cancel(const std::string& campaign_id,
                                std::chrono::system_clock::time_point deadline =
                                    std::chrono::system_clock::now() + std::chrono::seconds(30));

  // Registers a watcher; its queue first receives a snapshot of the campaign.
  StatusOr<std::shared_ptr<EventQueue>> Watch(const std::string& campaign_id,
                                              size_t max_backlog = 1000);
  void Unwatch(const std::string& campaign_id, const std::shared_ptr<EventQueue>& queue);

  // The latched fault ("" when none) and its reset.
  std::string fault() const;
  void ResetFaults();

  // The latched storage failure ("" when none): while it lasts no campaign starts or is accepted,
  // and an ended campaign's state the store refused is retried until it takes it. ResetFaults
  // clears it once that state is stored and the store takes a write again.
  std::string storage_error() const;
  // The state of `campaign_id` if it is newer than the store's (not yet persisted).
  std::optional<v1::Campaign> Unpersisted(const std::string& campaign_id) const;

  // Realtime pacing's timing since the start (RigCounters).
  using Timing = PacingCounters::Timing;
  Timing realtime_timing() const { return pacing_.timing(); }

  const SchedulerOptions& options() const { return options_; }
  std::string running_campaign() const;
  int queued() const;

 private:
  void Loop();
  void RunGuarded(const std::string& campaign_id);
  void RunCampaign(const std::string& campaign_id);
  // Replicate statistics of one point (or of every point) from the stored runs.
  void SummarizeStored(const std::string& campaign_id, std::optional<int> point_index);
  // Where the runner reports a campaign's runs: traces, store, events, pacing.
  class Execution final : public rig::RunSink {
   public:
    Execution(Scheduler* scheduler, v1::Campaign* campaign, CampaignEvents* events, bool realtime);
    rig::PointObserver Starting(int point_index, int replicate,
                                const rig::PlannedPoint& planned) override;
    Status Finished(const rig::PlannedPoint& run, const rig::PointResult& result,
                    const rig::CampaignProgress& progress) override;
    void Failed(int point_index, int replicate, const Status& error) override;

   private:
    Scheduler* scheduler_;
    v1::Campaign* campaign_;
    CampaignEvents* events_;
    bool realtime_;
    std::optional<RunRecorder> recorder_;
    std::optional<RealtimePacer> pacer_;
    long cycle_ = 0;
    Eigen::Quaterniond q_PS_ = Eigen::Quaterniond::Identity();       // the mount
    Eigen::Quaterniond q_BP_actual_ = Eigen::Quaterniond::Identity();  // the last cycle's pose
  };
  // Stores the campaign's end (or its return to the queue), tells watchers and DDS, and frees
  // the executor's slot.
  void EndCampaign(v1::Campaign* c, v1::CampaignState state, const std::string& message);
  void Heartbeat();
  // Persists `c` or keeps it pending (storage_error_) for the loop to retry.
  void Persist(const v1::Campaign& c);
  // Latches a storage failure (storage_error()).
  void LatchStorageError(const Status& error);
  // Retries storing the pending state; true when nothing is pending any more.
  bool RetryPending();
  // Latches a rig fault, durably (it survives a restart until ResetFaults).
  void LatchFault(const std::string& message);
  // At start-up: campaigns that crashed the server (the journal) are counted; a second crash
  // quarantines the campaign (FAILED with the reason).
  Status QuarantineCrashers();
  // The resolved spec of a request (preset, overrides, submitter), before planning.
  StatusOr<v1::CampaignSpec> ResolveRequest(const v1::SubmitCampaignRequest& request,
                                            const Submitter& who) const;
  // The campaign `who` created with `request_id`: its response when the spec is the same,
  // ALREADY_EXISTS when not, nullopt when the id is new.
  StatusOr<std::optional<v1::SubmitCampaignResponse>> ExistingRequest(
      const std::string& request_id, const Submitter& who, const v1::CampaignSpec& spec);

  SchedulerOptions options_;
  rig::Rig* rig_;
  storage::CampaignStore* store_;
  DdsPublisher* dds_;

  mutable std::mutex mutex_;
  std::mutex admission_mutex_;  // one submission at a time from the request-id check to insert
  // Plan checks: one per submitter, one per core; planning_ (the submitters planning) under
  // plan_mutex_ (a condition variable, not a timed_mutex: ThreadSanitizer does not see
  // std::timed_mutex's timed lock on this toolchain).
  std::mutex plan_mutex_;
  std::condition_variable plan_cv_;
  std::set<std::string> planning_;
  std::condition_variable wake_;
  bool stopping_ = false;
  std::string running_;
  std::atomic<bool> point_stop_{false};     // ramp the running point home
  std::atomic<bool> cancel_running_{false}; // ... and cancel its campaign
  Watchers watchers_;
  std::atomic<int> point_index_{-1};
  PacingCounters pacing_;
  std::string fault_;  // guarded by mutex_
  std::string storage_error_;                 // guarded by mutex_
  std::optional<v1::Campaign> pending_;       // guarded by mutex_
  std::thread executor_;
  std::thread heartbeat_;
};

// A globally unique campaign id: "cmp-" + 32 hex digits of randomness.
std::string NewCampaignId();

}  // namespace conelab::server
