#include "server/execution.h"

#include "core/math/rotation.h"
#include "proto/convert/results_convert.h"

namespace conelab::server {

Execution::Execution(const ExecutionContext& context, v1::Campaign* campaign,
                     CampaignEvents* events, bool realtime)
    : context_(context), campaign_(campaign), events_(events), realtime_(realtime) {}

rig::PointObserver Execution::Starting(int point_index, int replicate,
                                       const rig::PlannedPoint& planned) {
  const std::string& id = campaign_->campaign_id();
  DdsPublisher* dds = context_.dds;
  context_.point_index->store(point_index);
  events_->RunStarted(point_index, replicate, campaign_->runs_done(), campaign_->runs_total());
  recorder_.emplace(context_.store, id, point_index, replicate, context_.trace_decimation);
  pacer_.emplace(context_.servo_rate_hz, context_.pacing);
  cycle_ = 0;
  q_PS_ = MountRotation(planned.point.motion);
  q_BP_actual_ = Eigen::Quaterniond::Identity();
  rig::PointObserver observer;
  observer.on_cycle = [this, dds, &id, point_index](const rig::CycleSample& sample) {
    recorder_->AddCycle(sample);
    q_BP_actual_ = sample.actual.q_BP;
    if (cycle_++ % context_.dds_decimation == 0) dds->PublishCycle(id, point_index, sample);
    if (realtime_) pacer_->Cycle(sample.t_s);
  };
  observer.on_tilt = [this, dds, &id, point_index](const TiltReading& t) {
    recorder_->AddTilt(t);
    // The truth for the sensor frame: the platform's actual pose (this cycle's) and the mount.
    dds->PublishTilt(id, point_index, t, TiltOf(q_BP_actual_ * q_PS_));
  };
  if (context_.publish_raw_imu) {
    observer.on_imu = [dds, &id, point_index](const ImuSample& m) {
      dds->PublishImu(id, point_index, m);
    };
  }
  return observer;
}

Status Execution::Finished(const rig::PlannedPoint& run_point, const rig::PointResult& result,
                           const rig::CampaignProgress& progress) {
  const int index = progress.point_index, r = progress.replicate;
  storage::RunRecord run;
  run.campaign_id = campaign_->campaign_id();
  run.point = PointHeaderMessage(index, run_point.point);
  run.point.set_filter_time_constant_s(rig::FilterTimeConstantOf(run_point.device));
  run.replicate = r;
  run.seed = run_point.seed;
  run.simulated_s = result.simulated_s;
  if (result.roll) run.axes.push_back(AxisResultMessage("roll", r, *result.roll));
  if (result.pitch) run.axes.push_back(AxisResultMessage("pitch", r, *result.pitch));
  run.traces = recorder_->Finish();
  recorder_.reset();
  if (const Status stored = context_.store->InsertRun(run); !stored.ok()) {
    // Nothing of the run was written (one transaction); the campaign ends FAILED.
    context_.faults->LatchStorage(stored);
    events_->StorageError(index);
    return Status(stored.code(), "storing point " + std::to_string(index) + ", replicate " +
                                     std::to_string(r) + " failed: " + stored.message());
  }
  campaign_->set_runs_done(progress.runs_done);
  (void)context_.store->UpdateCampaign(*campaign_);
  // Replicate statistics once every replicate of the point is in.
  if (progress.point_complete) SummarizeStored(context_.store, campaign_->campaign_id(), index);
  events_->RunFinished(index, r, progress.runs_done, progress.runs_total, run.axes);
  return Status::Ok();
}

void Execution::Failed(int point_index, int replicate, const Status& error) {
  (void)replicate;
  recorder_.reset();
  (void)context_.store->DropPendingTraces();  // the run is not stored: nor is what it streamed
  if (error.code() == StatusCode::kAborted) {
    // The watchdog stopped the platform: latch the fault until an operator resets it.
    context_.faults->Latch(error.message());
    events_->Fault(point_index);
  }
}

void SummarizeStored(storage::CampaignStore* store, const std::string& campaign_id,
                     std::optional<int> point_index) {
  StatusOr<v1::CampaignResults> stored = store->Results(campaign_id);
  if (!stored.ok()) return;
  for (v1::PointResult p : stored->points()) {
    if (point_index && p.point_index() != *point_index) continue;
    SummarizePoint(&p);
    (void)store->InsertStatistics(campaign_id, p.point_index(), {p.stats().begin(), p.stats().end()});
  }
}

}  // namespace conelab::server
