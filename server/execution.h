// Where the campaign runner reports one campaign's runs in the server: each run's cycles and
// tilt readings to DDS (decimated) and to its trace recorder, realtime pacing of the servo loop,
// each finished run into the store (one transaction) with the campaign's progress and, once a
// point's replicates are all in, its statistics; a watchdog stop latches the rig's fault.
#pragma once

#include <atomic>
#include <optional>
#include <string>

#include <Eigen/Geometry>

#include "conelab/v1/rig_service.pb.h"
#include "rig/campaign.h"
#include "server/campaign_events.h"
#include "server/dds_publisher.h"
#include "server/realtime_pacer.h"
#include "server/rig_faults.h"
#include "server/run_recorder.h"
#include "storage/campaign_store.h"

namespace conelab::server {

// What an execution writes to; everything outlives it.
struct ExecutionContext {
  storage::CampaignStore* store = nullptr;
  DdsPublisher* dds = nullptr;
  RigFaults* faults = nullptr;
  PacingCounters* pacing = nullptr;
  std::atomic<int>* point_index = nullptr;  // the running point, for the status heartbeat
  double servo_rate_hz = 0.0;
  int trace_decimation = 10;  // platform trace: every Nth servo cycle
  int dds_decimation = 1;     // pose/legs on DDS: every Nth servo cycle
  bool publish_raw_imu = false;
};

// One run at a time: the observer's callbacks share the recorder, pacer and pose of the run in
// progress, so the runner must be given jobs = 1 (a rig moves one point at a time).
class Execution final : public rig::RunSink {
 public:
  // `campaign` (its progress is kept up to date) and `events` outlive the execution; `realtime`
  // paces the servo loop on the wall clock.
  Execution(const ExecutionContext& context, v1::Campaign* campaign, CampaignEvents* events,
            bool realtime);
  rig::PointObserver Starting(int point_index, int replicate,
                              const rig::PlannedPoint& planned) override;
  Status Finished(const rig::PlannedPoint& run, const rig::PointResult& result,
                  const rig::CampaignProgress& progress) override;
  void Failed(int point_index, int replicate, const Status& error) override;

 private:
  ExecutionContext context_;
  v1::Campaign* campaign_;
  CampaignEvents* events_;
  bool realtime_;
  std::optional<RunRecorder> recorder_;
  std::optional<RealtimePacer> pacer_;
  long cycle_ = 0;
  Eigen::Quaterniond q_PS_ = Eigen::Quaterniond::Identity();         // the mount
  Eigen::Quaterniond q_BP_actual_ = Eigen::Quaterniond::Identity();  // the last cycle's pose
};

// Replicate statistics of one point (or of every point) from the stored runs, into the store.
void SummarizeStored(storage::CampaignStore* store, const std::string& campaign_id,
                     std::optional<int> point_index);

}  // namespace conelab::server
