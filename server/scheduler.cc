#include "server/scheduler.h"

#include <chrono>
#include <cstdio>
#include <stdexcept>

#include <spdlog/spdlog.h>

#include "proto/convert/results_convert.h"
#include "rig/plan.h"
#include "server/crash_journal.h"
#include "server/execution.h"

namespace conelab::server {
namespace {

double NowUnix() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

}  // namespace

// ---- Scheduler ----

Scheduler::Scheduler(SchedulerOptions options, rig::Rig* rig, storage::CampaignStore* store,
                     DdsPublisher* dds)
    : options_(std::move(options)),
      rig_(rig),
      store_(store),
      dds_(dds),
      faults_(store),
      admission_(&options_, rig, store),
      watchers_(options_.rig_id) {
  options_.bounds.servo_rate_hz = rig_->Capabilities().servo_rate_hz;
}

Scheduler::~Scheduler() { Stop(); }

Status Scheduler::Start() {
  // A latched fault survives restarts: only ResetFaults clears it.
  CONELAB_RETURN_IF_ERROR(faults_.Load());
  CONELAB_RETURN_IF_ERROR(QuarantineCrashers());
  // Unfinished runs run again from their start: what they streamed is dropped.
  CONELAB_RETURN_IF_ERROR(store_->DropPendingTraces());
  StatusOr<int> requeued = store_->RequeueRunning(options_.rig_id);
  if (!requeued.ok()) return requeued.status();
  executor_ = std::thread([this] { Loop(); });
  heartbeat_ = std::thread([this] { Heartbeat(); });
  return Status::Ok();
}

void Scheduler::Stop() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (stopping_ && !executor_.joinable()) return;
    stopping_ = true;
  }
  point_stop_.store(true);
  wake_.notify_all();
  if (executor_.joinable()) executor_.join();
  if (heartbeat_.joinable()) heartbeat_.join();
}

Status Scheduler::QuarantineCrashers() {
  if (options_.crash_journal.empty()) return Status::Ok();
  // The journal is emptied only once every crash in it is counted: a store that refuses the
  // count now finds it again at the next start.
  const std::vector<CrashRecord> crashes = ReadCrashJournal(options_.crash_journal);
  if (crashes.empty()) return Status::Ok();
  for (const CrashRecord& crash : crashes) {
    StatusOr<int> count = store_->RecordCrash(crash.campaign_id);
    if (count.status().code() == StatusCode::kNotFound) continue;  // not in this database
    if (!count.ok()) return count.status();
    spdlog::error("the server died ({}) while campaign {} ran ({} time{})", crash.cause,
                  crash.campaign_id, *count, *count == 1 ? "" : "s");
    if (*count < 2) continue;  // once may be bad luck: it resumes
    StatusOr<v1::Campaign> c = store_->GetCampaign(crash.campaign_id);
    if (!c.ok() || (c->state() != v1::CAMPAIGN_STATE_RUNNING &&
                    c->state() != v1::CAMPAIGN_STATE_QUEUED)) {
      continue;
    }
    c->set_state(v1::CAMPAIGN_STATE_FAILED);
    c->set_finished_unix_s(NowUnix());
    c->set_message("quarantined: the server died " + std::to_string(*count) + " times while it "
                   "ran (last " + crash.cause + "); it is not retried (" +
                   std::to_string(c->runs_done()) + " runs kept)");
    CONELAB_RETURN_IF_ERROR(store_->UpdateCampaign(*c));
  }
  return ClearCrashJournal(options_.crash_journal);
}

void Scheduler::ResetFaults() {
  faults_.Reset();
  dds_->PublishEvent("", -1, "faults_reset", "{}");
  wake_.notify_all();
}

std::string Scheduler::running_campaign() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return running_;
}

int Scheduler::queued() const {
  const StatusOr<std::vector<std::string>> q = store_->QueuedCampaigns(options_.rig_id);
  return q.ok() ? static_cast<int>(q->size()) : 0;
}

StatusOr<v1::SubmitCampaignResponse> Scheduler::Submit(const v1::SubmitCampaignRequest& request,
                                                      const Submitter& who,
                                                      const std::function<bool()>& client_gone) {
  if (request.request_id().size() > 128) {
    return InvalidArgument("request_id must be at most 128 characters, got " +
                           std::to_string(request.request_id().size()));
  }
  if (const std::string broken = storage_error(); !broken.empty()) {
    return Unavailable(broken + "; the rig takes campaigns again after the storage is fixed and "
                       "the fault reset (conelab rig reset)");
  }
  StatusOr<v1::SubmitCampaignResponse> r = admission_.Admit(request, who, client_gone);
  if (!r.ok() || !r->created()) return r;
  spdlog::info("campaign {} queued by {}", r->campaign_id(), who.name.empty() ? "a local caller" : who.name);
  CampaignEvents(r->campaign_id(), &watchers_, dds_).Queued();
  wake_.notify_all();
  StatusOr<std::vector<std::string>> queue = store_->QueuedCampaigns(options_.rig_id);
  if (queue.ok()) {
    for (size_t i = 0; i < queue->size(); ++i) {
      if ((*queue)[i] == r->campaign_id()) r->set_queue_position(static_cast<int>(i));
    }
  }
  return r;
}

StatusOr<v1::Campaign> Scheduler::Cancel(const std::string& campaign_id,
                                         std::chrono::system_clock::time_point deadline) {
  StatusOr<v1::Campaign> c = store_->GetCampaign(campaign_id);
  if (!c.ok()) return c.status();
  if (c->state() != v1::CAMPAIGN_STATE_QUEUED && c->state() != v1::CAMPAIGN_STATE_RUNNING) {
    return FailedPrecondition("campaign '" + campaign_id + "' has already ended (" +
                              CampaignStateWord(c->state()) + ")");
  }
  bool queued = false;
  {
    // Under the lock the executor takes a campaign with: either it has it (stop it) or it
    // will find it cancelled when it looks again.
    std::lock_guard<std::mutex> lock(mutex_);
    if (running_ == campaign_id) {
      cancel_running_.store(true);
      point_stop_.store(true);
    } else if (c->state() == v1::CAMPAIGN_STATE_QUEUED) {
      c->set_state(v1::CAMPAIGN_STATE_CANCELLED);
      c->set_finished_unix_s(NowUnix());
      c->set_message("cancelled before it started");
      CONELAB_RETURN_IF_ERROR(store_->UpdateCampaign(*c));
      queued = true;
    }
  }
  if (queued) {
    CampaignEvents(campaign_id, &watchers_, dds_).Ended(*c);  // watchers and DDS, as every end
    return *c;
  }
  // The executor finishes the cancellation (ramps home, stores the state); wait for it.
  while (std::chrono::system_clock::now() < deadline) {
    StatusOr<v1::Campaign> now = store_->GetCampaign(campaign_id);
    if (!now.ok()) return now.status();
    if (now->state() != v1::CAMPAIGN_STATE_RUNNING && now->state() != v1::CAMPAIGN_STATE_QUEUED) {
      return *now;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return Status(StatusCode::kDeadlineExceeded,
                "cancel of '" + campaign_id + "' requested; the platform is still ramping home "
                "(watch or get the campaign for its end)");
}

StatusOr<std::shared_ptr<EventQueue>> Scheduler::Watch(const std::string& campaign_id,
                                                       size_t max_backlog) {
  StatusOr<v1::Campaign> c = store_->GetCampaign(campaign_id);
  if (!c.ok()) return c.status();
  auto queue = std::make_shared<EventQueue>(max_backlog);
  watchers_.Add(campaign_id, queue);
  // Read again after registering so no transition between the read and the registration is lost.
  c = store_->GetCampaign(campaign_id);
  if (!c.ok()) return c.status();
  v1::CampaignEvent snapshot;
  snapshot.set_campaign_id(campaign_id);
  snapshot.set_rig_id(options_.rig_id);
  snapshot.set_runs_done(c->runs_done());
  snapshot.set_runs_total(c->runs_total());
  const bool ended = c->state() != v1::CAMPAIGN_STATE_QUEUED &&
                     c->state() != v1::CAMPAIGN_STATE_RUNNING;
  if (ended) {
    *snapshot.mutable_campaign_finished() = *c;
  } else {
    *snapshot.mutable_snapshot() = *c;
  }
  queue->Push(snapshot);
  if (ended) queue->Close();
  return queue;
}

void Scheduler::Unwatch(const std::string& campaign_id, const std::shared_ptr<EventQueue>& queue) {
  watchers_.Remove(campaign_id, queue);
}

void Scheduler::Heartbeat() {
  while (true) {
    {
      std::unique_lock<std::mutex> lock(mutex_);
      if (wake_.wait_for(lock, std::chrono::seconds(1), [&] { return stopping_; })) return;
    }
    const std::string running = running_campaign();
    const bool faulted = !fault().empty() || !storage_error().empty();
    dds_->PublishStatus(faulted ? "fault" : running.empty() ? "idle" : "running", running,
                        point_index_.load(), faulted ? 1u : 0u);
  }
}

void Scheduler::Loop() {
  while (true) {
    {
      std::unique_lock<std::mutex> lock(mutex_);
      if (stopping_) return;
    }
    // A storage failure holds the queue until it is reset (and the store takes writes again).
    faults_.RetryPending();
    const bool storage_ok = storage_error().empty();
    StatusOr<std::vector<std::string>> queue = store_->QueuedCampaigns(options_.rig_id);
    if (storage_ok && fault().empty() && queue.ok() && !queue->empty()) {  // a latched fault holds the queue
      RunGuarded(queue->front());
      continue;
    }
    std::unique_lock<std::mutex> lock(mutex_);
    wake_.wait_for(lock, std::chrono::milliseconds(500), [&] { return stopping_; });
  }
}

// Nothing leaves the executor thread: an exception out of a campaign (a bug, memory exhausted)
// fails that campaign and latches a fault — the rig's state is not known, so it holds until an
// operator has looked.
void Scheduler::RunGuarded(const std::string& id) {
  std::string what;
  SetCrashJournalCampaign(id);
  try {
    RunCampaign(id);
  } catch (const std::exception& e) {
    what = e.what();
  } catch (...) {
    what = "unknown exception";
  }
  SetCrashJournalCampaign("");
  if (what.empty()) return;
  const std::string message = "internal error while running campaign " + id + ": " + what;
  spdlog::error("{}", message);
  (void)store_->DropPendingTraces();
  faults_.Latch(message + "; the rig holds until a reset");
  StatusOr<v1::Campaign> c = store_->GetCampaign(id);
  if (c.ok() && (c->state() == v1::CAMPAIGN_STATE_RUNNING || c->state() == v1::CAMPAIGN_STATE_QUEUED)) {
    EndCampaign(&*c, v1::CAMPAIGN_STATE_FAILED, message);
  } else {
    std::lock_guard<std::mutex> lock(mutex_);
    running_.clear();
    point_index_.store(-1);
  }
}

void Scheduler::EndCampaign(v1::Campaign* c, v1::CampaignState state, const std::string& message) {
  c->set_state(state);
  c->set_message(message);
  if (state != v1::CAMPAIGN_STATE_QUEUED) c->set_finished_unix_s(NowUnix());
  faults_.Persist(*c);
  CampaignEvents(c->campaign_id(), &watchers_, dds_).Ended(*c);
  std::lock_guard<std::mutex> lock(mutex_);
  running_.clear();
  point_index_.store(-1);
}

void Scheduler::RunCampaign(const std::string& id) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (stopping_) return;
    running_ = id;
    cancel_running_.store(false);
    point_stop_.store(false);
  }
  // Read once the campaign is taken: a cancel before that has stored CANCELLED (Cancel decides
  // under the same lock), one after it stops the run.
  StatusOr<v1::Campaign> loaded = store_->GetCampaign(id);
  if (!loaded.ok() || loaded->state() != v1::CAMPAIGN_STATE_QUEUED) {
    std::lock_guard<std::mutex> lock(mutex_);
    running_.clear();
    return;
  }
  v1::Campaign c = *std::move(loaded);
  auto finish = [&](v1::CampaignState state, const std::string& message) {
    EndCampaign(&c, state, message);
  };

  StatusOr<rig::Campaign> plan = PlanCampaign(c.spec(), rig_->Capabilities(), options_.bounds,
                                              [this] { return point_stop_.load(); });
  if (plan.status().code() == StatusCode::kCancelled) {  // stopped during the check
    if (cancel_running_.load()) {
      finish(v1::CAMPAIGN_STATE_CANCELLED, "cancelled before it started");
    } else {
      finish(v1::CAMPAIGN_STATE_QUEUED, "interrupted by a server stop; resumes at the next start");
    }
    return;
  }
  if (!plan.ok()) {
    finish(v1::CAMPAIGN_STATE_FAILED, plan.status().message());
    return;
  }
  StatusOr<std::set<std::pair<int, int>>> done = store_->FinishedRuns(id);
  if (!done.ok()) {
    finish(v1::CAMPAIGN_STATE_FAILED, done.status().message());
    return;
  }
  c.set_state(v1::CAMPAIGN_STATE_RUNNING);
  if (c.started_unix_s() == 0) c.set_started_unix_s(NowUnix());
  c.set_runs_done(static_cast<int>(done->size()));
  if (const Status s = store_->UpdateCampaign(c); !s.ok()) {
    faults_.LatchStorage(s);
    finish(v1::CAMPAIGN_STATE_FAILED, "starting failed: " + s.message());
    return;
  }
  CampaignEvents events(id, &watchers_, dds_);
  events.Started();
  const bool realtime = c.pacing() == v1::PACING_REALTIME;
  const RealtimePriority priority(realtime ? options_.realtime_priority : 0);
  Execution execution(ExecutionContextFor(realtime), &c, &events, realtime);
  rig::RunOptions run;
  run.jobs = 1;  // the rig runs one point at a time (and an Execution follows one run)
  run.skip = *std::move(done);
  run.stop = rig::StopToken(&point_stop_);
  EndRun(&c, rig::RunCampaign(*rig_, *plan, run, &execution).status());
}

ExecutionContext Scheduler::ExecutionContextFor(bool realtime) {
  ExecutionContext context;
  context.store = store_;
  context.dds = dds_;
  context.faults = &faults_;
  context.pacing = &pacing_;
  context.point_index = &point_index_;
  context.servo_rate_hz = rig_->Capabilities().servo_rate_hz;
  context.trace_decimation = options_.trace_decimation;
  context.dds_decimation = realtime ? options_.dds_decimation : options_.fast_dds_decimation;
  context.publish_raw_imu = options_.publish_raw_imu;
  return context;
}

void Scheduler::EndRun(v1::Campaign* c, const Status& ran) {
  const std::string& id = c->campaign_id();
  auto finish = [&](v1::CampaignState state, const std::string& message) {
    EndCampaign(c, state, message);
  };
  // CANCELLED is a stop the executor asked for; anything else is the campaign's failure.
  if (!ran.ok() && (ran.code() != StatusCode::kCancelled || !point_stop_.load())) {
    finish(v1::CAMPAIGN_STATE_FAILED, ran.message());
    return;
  }
  if (cancel_running_.load()) {
    finish(v1::CAMPAIGN_STATE_CANCELLED, "cancelled; " + std::to_string(c->runs_done()) + " of " +
                                             std::to_string(c->runs_total()) + " runs kept");
  } else if (point_stop_.load()) {
    if (c->spec().on_interrupt() == v1::INTERRUPT_POLICY_MARK_INTERRUPTED) {
      finish(v1::CAMPAIGN_STATE_INTERRUPTED, "interrupted by a server stop; on_interrupt asks not "
                                             "to resume (" + std::to_string(c->runs_done()) +
                                             " runs kept)");
    } else {
      finish(v1::CAMPAIGN_STATE_QUEUED, "interrupted by a server stop; resumes at the next start");
    }
  } else {
    // Statistics of every point (again): a crash between a point's last run and its statistics
    // must not leave them missing after the resume.
    SummarizeStored(store_, id, std::nullopt);
    finish(v1::CAMPAIGN_STATE_FINISHED, "");
  }
}

}  // namespace conelab::server
