// The rig's campaign scheduler: a persistent queue (in the store) and one executor thread that
// runs one campaign on the platform at a time, highest priority first, then in submission order:
// the queue and the campaign's state machine. Admission (server/admission.h) checks and queues a
// submission; the runner (rig/campaign.h) drives the rig backend through each run, reporting to an
// Execution (server/execution.h): samples stream live on DDS, results and traces go to the store
// atomically, and watchers get progress events. The latches are RigFaults (server/rig_faults.h).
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
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include "conelab/v1/rig_service.pb.h"
#include "rig/campaign.h"
#include "rig/rig.h"
#include "server/admission.h"
#include "server/campaign_events.h"
#include "server/dds_publisher.h"
#include "server/execution.h"
#include "server/realtime_pacer.h"
#include "server/rig_faults.h"
#include "server/scheduler_options.h"
#include "storage/campaign_store.h"

namespace conelab::server {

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
  std::string fault() const { return faults_.fault(); }
  void ResetFaults();

  // The latched storage failure ("" when none): while it lasts no campaign starts or is accepted,
  // and an ended campaign's state the store refused is retried until it takes it. ResetFaults
  // clears it once that state is stored and the store takes a write again.
  std::string storage_error() const { return faults_.storage_error(); }
  // The state of `campaign_id` if it is newer than the store's (not yet persisted).
  std::optional<v1::Campaign> Unpersisted(const std::string& campaign_id) const {
    return faults_.Unpersisted(campaign_id);
  }

  // Realtime pacing's timing since the start (RigCounters).
  using Timing = PacingCounters::Timing;
  Timing realtime_timing() const { return pacing_.timing(); }

  const SchedulerOptions& options() const { return options_; }
  std::string running_campaign() const;
  // The index of the point running (-1: none).
  int running_point() const { return point_index_.load(); }
  int queued() const;

 private:
  void Loop();
  void RunGuarded(const std::string& campaign_id);
  void RunCampaign(const std::string& campaign_id);
  // Where an execution of a campaign writes (pacing decides the DDS decimation).
  ExecutionContext ExecutionContextFor(bool realtime);
  // The state a campaign ends in once the runner returned `ran`.
  void EndRun(v1::Campaign* c, const Status& ran);
  // Stores the campaign's end (or its return to the queue), tells watchers and DDS, and frees
  // the executor's slot.
  void EndCampaign(v1::Campaign* c, v1::CampaignState state, const std::string& message);
  void Heartbeat();
  // At start-up: campaigns that crashed the server (the journal) are counted; a second crash
  // quarantines the campaign (FAILED with the reason).
  Status QuarantineCrashers();

  SchedulerOptions options_;
  rig::Rig* rig_;
  storage::CampaignStore* store_;
  DdsPublisher* dds_;
  RigFaults faults_;
  Admission admission_;

  mutable std::mutex mutex_;
  std::condition_variable wake_;
  bool stopping_ = false;
  std::string running_;
  std::atomic<bool> point_stop_{false};     // ramp the running point home
  std::atomic<bool> cancel_running_{false}; // ... and cancel its campaign
  Watchers watchers_;
  std::atomic<int> point_index_{-1};
  PacingCounters pacing_;
  std::thread executor_;
  std::thread heartbeat_;
};

}  // namespace conelab::server
