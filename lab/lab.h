// The lab: every rig labd drives (followed by polling each rig's GetRigInfo), one queue of lab
// campaigns, admission by each rig's own planner on the capabilities it reports, dispatch through
// the rig's RigService with the lab campaign's id as the idempotent request id, and the results
// pulled into the lab's store point by point, each with the rig that ran it.
//
// Queue order: the highest effective priority first — the campaign's priority [0, 100] plus
// aging_per_minute (1) per minute it has waited (nothing starves), less fair_share_penalty (10)
// per campaign of its submitter running or started within the hour (a user with many queued
// campaigns does not hold the lab) — then submission order. A rig is dispatched to when it is
// reachable, healthy, idle (nothing running or queued on it) and can run the campaign.
//
// Failover: a rig that has not answered for rig_timeout_s while running a lab campaign loses it:
// the points it finished stay the lab's, the others go back to the queue as the campaign's next
// attempt (each point with the seed it has in the whole campaign) for another capable rig. A
// point is the lab's once: the first finished result pulled for it is kept (LabStore::PutPoint),
// attributed to the rig that ran it. When the silent rig answers again, its stale run is
// cancelled and what it finished meanwhile that nobody else has is adopted. Restart: queued
// campaigns stay queued; running ones are followed again on their rig (the dispatch is
// idempotent: the same request id finds the same rig campaign).
//
// Thread-safe. One thread polls each rig; one dispatcher thread runs the queue.
#pragma once

#include <atomic>
#include <condition_variable>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "clients/cpp/client/rig_client.h"
#include "conelab/v1/config.pb.h"
#include "conelab/v1/lab_service.pb.h"
#include "core/common/status.h"
#include "lab/heartbeats.h"
#include "lab/lab_store.h"
#include "rig/campaign.h"
#include "rig/rig.h"

namespace conelab::lab {

class Lab {
 public:
  // `config` resolved (lab/lab_config.h). Rig credentials are read here. `heartbeats` (may be
  // null: liveness by gRPC polls alone) outlives the lab.
  static StatusOr<std::unique_ptr<Lab>> Create(const v1::LabConfig& config, LabStore* store,
                                               const HeartbeatMonitor* heartbeats = nullptr);
  ~Lab();

  // Loads the store's campaigns and starts polling and dispatching.
  Status Start();
  void Stop();

  std::vector<v1::LabRig> Rigs();
  // Admission and queueing: the rigs that can run it, or INVALID_ARGUMENT naming the point and
  // the nearest rig's limit; FAILED_PRECONDITION when no rig is known to the lab yet.
  // Of `rigs`, the largest set with one inclinometer (device serial) mounted, in their order.
  std::vector<std::string> SameDeviceRigs(const std::vector<std::string>& rigs);
  StatusOr<v1::SubmitLabCampaignResponse> Submit(const v1::SubmitLabCampaignRequest& request,
                                                 const std::string& submitter);
  StatusOr<v1::LabCampaign> Get(const std::string& campaign_id);
  std::vector<v1::LabCampaign> List();
  // `admin`: may cancel anybody's; else only the submitter's own.
  StatusOr<v1::LabCampaign> Cancel(const std::string& campaign_id, const std::string& caller,
                                   bool admin);
  StatusOr<v1::LabCampaignResults> Results(const std::string& campaign_id);
  // `role` the caller's: drain needs an operator, maintenance / retired / active an admin (an
  // operator may end a drain).
  StatusOr<v1::LabRig> SetRigState(const v1::SetRigStateRequest& request, v1::Role role);
  StatusOr<v1::Reservation> Reserve(const v1::ReserveRequest& request, const std::string& holder);
  StatusOr<v1::Reservation> Renew(const std::string& reservation_id, const std::string& caller, bool admin);
  StatusOr<v1::Reservation> Release(const std::string& reservation_id, const std::string& caller, bool admin);
  // A rig's health checks and control chart; NOT_FOUND for a rig the lab does not have.
  StatusOr<v1::ListHealthChecksResponse> HealthChecks(const std::string& rig_id);
  // Queues a health check of the rig at once (FAILED_PRECONDITION when one is queued already,
  // checks are disabled or the rig is retired).
  StatusOr<v1::LabRig> CheckRig(const std::string& rig_id, const std::string& caller);

 private:
  struct RigState {
    v1::LabRigEntry entry;
    std::unique_ptr<client::RigClient> client;
    std::optional<v1::RigInfo> info;
    std::optional<rig::RigCapabilities> capabilities;  // from the first info
    rig::RigBounds bounds;
    double last_ok_s = -1.0;      // monotonic seconds of the last answer
    std::string error;
    std::string lab_campaign;     // the lab campaign it runs
    std::string admin_state = "active";  // active | drain | maintenance | retired
    std::string admin_reason;
    // A reservation: pending (claimed, waiting for the rig to be idle) or active until expires.
    std::string reservation_id, reserved_by;
    bool reservation_active = false;
    std::set<std::string> foreign;  // rig campaigns checked and found not to be the lab's
    // Health checks: whether one has run and the last passed, the one queued or running, the
    // passed readings (the control chart), whether the rig had a latched fault last seen.
    bool checked = false, health_ok = false, had_fault = false, lost = false;
    bool rescan = false;  // unreachable since its runs were last looked at
    bool wrong_rig = false;  // the server at its endpoint is another rig (last poll)
    std::string check_campaign;
    std::string check_asked_by;  // CheckRig: a check is due now, asked for by this caller
    HealthCheckRow last_check;
    std::vector<std::array<double, 4>> chart;
    double reservation_lease_s = 0.0, reservation_expires_s = 0.0;  // monotonic
    // Wall seconds per planned motion second of its last finished lab campaign (1 in realtime
    // pacing; a twin in fast pacing is quicker), for ETAs.
    double pace = 1.0;
  };
  struct Entry {
    LabCampaignRow row;
    double queued_since_s = 0.0;  // monotonic, for aging
    int64_t last_runs_done = -1;  // the rig's progress when its results were last pulled
    int64_t runs_total = 0;       // of the rig campaign (points x replicates)
    double dispatched_s = -1.0;   // monotonic, when the current attempt's rig accepted it
    double progress_s = -1.0;     // monotonic, when its runs_done last changed
    mutable std::string logged;   // the transition last logged (state, rig, rig campaign, attempt)
  };

  // What a rig campaign's points are to the lab, copied under the lock: its lab campaign, the
  // attempt it runs (none: every point), the spec, the rig as it reported itself, the
  // replicates of the campaign and of the whole campaign (a shard of replicates merges).
  struct Source {
    v1::LabCampaign campaign;
    std::optional<v1::LabAttempt> attempt;
    v1::CampaignSpec spec;
    v1::RigInfo info;
    std::string rig_id;  // the lab's id of the rig (its entry's)
    int replicates = 0, total = 0;
  };
  struct Dispatch {
    std::string campaign_id;
    client::RigClient* client;
    v1::SubmitCampaignRequest request;
  };

  Lab(v1::LabConfig config, LabStore* store, const HeartbeatMonitor* heartbeats)
      : config_(std::move(config)), store_(store), heartbeats_(heartbeats) {}
  void PollLoop(size_t rig);
  void DispatchLoop();
  // One pass of the dispatcher (mutex_ held by the caller for the choices; rig calls outside).
  void DispatchOnce();
  void Follow(const std::string& campaign_id);
  // A rig that comes back running a lab campaign the lab has since given to another rig (it was
  // silent too long): the stale run is cancelled there, its points are the other rig's.
  // Points such a run finished that no other rig has are adopted (attributed to this rig), once.
  void Reconcile(RigState* rig, const std::string& rig_campaign_id);
  // A rig answering again after it was unreachable: its ended runs of open lab campaigns are
  // reconciled (their finished points adopted).
  void Rescan(RigState* rig);
  // The points of the campaign (indices into its spec) not finished in the lab's results.
  StatusOr<std::vector<int>> Unfinished(const Entry& e);
  void CountFinished(Entry* e);  // points_done from the lab's results (mutex_ held)
  Source SourceOf(const Entry& e, int attempt, const RigState& rig) const;  // mutex_ held
  // Stores point `point` (its index the rig campaign's) pulled from `source`: at its index in
  // the lab's results, with its rig and provenance, a block of replicates merged; false when
  // the lab already holds it finished or the index is none of the attempt's.
  StatusOr<bool> Take(const Source& source, v1::PointResult point);
  // The submission of the campaign's current attempt to `rig` (mutex_ held).
  Dispatch MakeDispatch(const RigState& rig, const Entry& e) const;
  // Queues the health check of a rig when one is due (mutex_ held).
  void ScheduleCheck(RigState* rig, double now);
  // The check campaign of the rig: its tag's (health_check.spec_by_tag) or the default.
  v1::CampaignSpec CheckSpecFor(const RigState& rig) const;
  // The specification and control limits of a chart of passed checks.
  std::vector<v1::ControlLimit> ControlLimits(const std::vector<std::array<double, 4>>& chart) const;
  // A finished health check's verdict from its readings (mutex_ held).
  void Judge(RigState* rig, bool ran, const std::string& why, const std::array<double, 4>& values);
  // A sharded campaign's state, progress and rigs from its shards' (mutex_ held).
  void UpdateParent(const std::string& parent_id);
  // gRPC answered within rig_timeout_s (it can be dispatched to).
  bool Reachable(const RigState& rig, double now) const;
  // Reachable, or its DDS heartbeat arrived within rig_timeout_s (it keeps its campaign).
  bool Alive(const RigState& rig, double now) const;
  std::optional<Heartbeat> HeartbeatOf(const RigState& rig, double now) const;  // a fresh one
  std::string StateOf(const RigState& rig, double now) const;
  int QueuePosition(const std::string& campaign_id) const;  // mutex_ held
  // The effective priority of a queued campaign given each submitter's recent campaigns
  // (Usage: running or started within the hour), mutex_ held.
  std::map<std::string, int> Usage() const;
  double Score(const Entry& e, double now, const std::map<std::string, int>& usage) const;
  // Seconds until the campaign ends on a rig of pace `pace` (mutex_ held).
  double Remaining(const Entry& e, double now, double pace) const;
  // Wall seconds per planned second of the campaign on the rig: 1 in realtime pacing, the rig's
  // measured pace in fast pacing.
  double PaceOf(const Entry& e, const RigState& rig) const;
  // Every open campaign's ETA [s] (-1: no capable rig in service), mutex_ held.
  std::map<std::string, double> Forecast(double now) const;
  // mutex_ held; `forecast` (Forecast's, computed once for a list) or computed here.
  v1::LabCampaign Public(const Entry& e, const std::map<std::string, double>* forecast = nullptr) const;
  v1::LabRig PublicRig(const RigState& rig, double now) const;  // mutex_ held
  v1::Reservation PublicReservation(const RigState& rig, double now) const;  // mutex_ held
  // Whether the dispatcher may give the rig a campaign (mutex_ held).
  bool Dispatchable(const RigState& rig, double now) const;
  RigState* FindReservation(const std::string& reservation_id);  // mutex_ held
  void Persist(const Entry& e);

  v1::LabConfig config_;
  LabStore* store_;
  const HeartbeatMonitor* heartbeats_;
  std::mutex mutex_;
  std::condition_variable wake_;
  std::vector<std::unique_ptr<RigState>> rigs_;
  std::map<std::string, Entry> campaigns_;
  std::vector<std::string> order_;  // campaign ids in submission order
  std::atomic<bool> stopping_{false};
  std::vector<std::thread> threads_;
  int64_t next_number_ = 1;
};

}  // namespace conelab::lab
