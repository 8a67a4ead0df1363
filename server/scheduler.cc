#include "server/scheduler.h"


#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <random>
#include <stdexcept>

#include <google/protobuf/util/message_differencer.h>

#include "core/common/format.h"
#include "core/math/rotation.h"
#include "core/math/units.h"
#include "rig/plan.h"
#include "proto/convert/results_convert.h"
#include "rig/campaign.h"
#include "server/crash_journal.h"

namespace conelab::server {
namespace {

double NowUnix() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

constexpr const char* kLatchedFaultKey = "latched_fault";

}  // namespace

std::string NewCampaignId() {
  static std::mutex mutex;
  static std::mt19937_64 rng([] {
    std::random_device device;
    return (static_cast<uint64_t>(device()) << 32) ^ device() ^
           static_cast<uint64_t>(std::chrono::steady_clock::now().time_since_epoch().count());
  }());
  std::lock_guard<std::mutex> lock(mutex);
  char buffer[40];
  std::snprintf(buffer, sizeof buffer, "cmp-%016llx%016llx",
                static_cast<unsigned long long>(rng()), static_cast<unsigned long long>(rng()));
  return buffer;
}

// ---- Scheduler ----

Scheduler::Scheduler(SchedulerOptions options, rig::Rig* rig, storage::CampaignStore* store,
                     DdsPublisher* dds)
    : options_(std::move(options)), rig_(rig), store_(store), dds_(dds), watchers_(options_.rig_id) {
  options_.bounds.servo_rate_hz = rig_->Capabilities().servo_rate_hz;
}

Scheduler::~Scheduler() { Stop(); }

Status Scheduler::Start() {
  // A latched fault survives restarts: only ResetFaults clears it.
  StatusOr<std::string> latched = store_->GetMeta(kLatchedFaultKey);
  if (!latched.ok()) return latched.status();
  {
    std::lock_guard<std::mutex> lock(mutex_);
    fault_ = *latched;
  }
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

std::string Scheduler::fault() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return fault_;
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
    std::fprintf(stderr, "conelab-rigd: the server died (%s) while campaign %s ran (%d time%s)\n",
                 crash.cause.c_str(), crash.campaign_id.c_str(), *count, *count == 1 ? "" : "s");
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

void Scheduler::LatchFault(const std::string& message) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    fault_ = message;
  }
  // Durable: a restart does not clear it. A store that refuses the write latches its own fault.
  if (const Status s = store_->SetMeta(kLatchedFaultKey, message); !s.ok()) LatchStorageError(s);
}

void Scheduler::ResetFaults() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    fault_.clear();
  }
  if (const Status s = store_->SetMeta(kLatchedFaultKey, ""); !s.ok()) LatchStorageError(s);
  // A storage error clears once the pending state is stored and the store takes a write.
  if (!storage_error().empty() && RetryPending() && store_->Ping().ok()) {
    std::lock_guard<std::mutex> lock(mutex_);
    storage_error_.clear();
  }
  dds_->PublishEvent("", -1, "faults_reset", "{}");
  wake_.notify_all();
}

std::string Scheduler::storage_error() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return storage_error_;
}

std::optional<v1::Campaign> Scheduler::Unpersisted(const std::string& campaign_id) const {
  std::lock_guard<std::mutex> lock(mutex_);
  if (pending_ && pending_->campaign_id() == campaign_id) return pending_;
  return std::nullopt;
}

void Scheduler::Persist(const v1::Campaign& c) {
  const Status s = store_->UpdateCampaign(c);
  std::lock_guard<std::mutex> lock(mutex_);
  if (s.ok()) {
    if (pending_ && pending_->campaign_id() == c.campaign_id()) pending_.reset();
    return;
  }
  storage_error_ = "storage: " + s.message();
  pending_ = c;
}

void Scheduler::LatchStorageError(const Status& error) {
  std::lock_guard<std::mutex> lock(mutex_);
  storage_error_ = "storage: " + error.message();
}

bool Scheduler::RetryPending() {
  std::optional<v1::Campaign> pending;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    pending = pending_;
  }
  if (pending && store_->UpdateCampaign(*pending).ok()) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (pending_ && pending_->campaign_id() == pending->campaign_id()) pending_.reset();
  }
  std::lock_guard<std::mutex> lock(mutex_);
  return !pending_.has_value();
}

std::string Scheduler::running_campaign() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return running_;
}

int Scheduler::queued() const {
  const StatusOr<std::vector<std::string>> q = store_->QueuedCampaigns(options_.rig_id);
  return q.ok() ? static_cast<int>(q->size()) : 0;
}

StatusOr<v1::CampaignSpec> Scheduler::ResolveRequest(const v1::SubmitCampaignRequest& request,
                                                     const Submitter& who) const {
  StatusOr<v1::CampaignSpec> resolved = ResolveSubmission(request);
  if (!resolved.ok()) return resolved.status();
  v1::CampaignSpec& spec = *resolved;
  if (!v1::Pacing_IsValid(spec.pacing())) return InvalidArgument("pacing: unknown value");
  spec.set_submitter(who.name);
  if (!v1::InterruptPolicy_IsValid(spec.on_interrupt())) {
    return InvalidArgument("on_interrupt: unknown value");
  }
  if (spec.priority() < kMinPriority || spec.priority() > kMaxPriority) {
    return InvalidArgument("priority must be in [" + std::to_string(kMinPriority) + ", " +
                           std::to_string(kMaxPriority) + "], got " +
                           std::to_string(spec.priority()));
  }
  if (spec.priority() > kMaxOperatorPriority && !who.admin) {
    return PermissionDenied("priority " + std::to_string(spec.priority()) + " is above " +
                            std::to_string(kMaxOperatorPriority) + ": the top of the range needs "
                            "the admin role");
  }
  return resolved;
}

StatusOr<std::optional<v1::SubmitCampaignResponse>> Scheduler::ExistingRequest(
    const std::string& request_id, const Submitter& who, const v1::CampaignSpec& spec) {
  if (request_id.empty()) return std::optional<v1::SubmitCampaignResponse>();
  StatusOr<std::optional<std::string>> found =
      store_->FindRequest(options_.rig_id, who.name, request_id);
  if (!found.ok()) return found.status();
  if (!*found) return std::optional<v1::SubmitCampaignResponse>();
  StatusOr<v1::Campaign> stored = store_->GetCampaign(**found);
  if (!stored.ok()) return stored.status();
  if (!google::protobuf::util::MessageDifferencer::Equals(stored->spec(), spec)) {
    return AlreadyExists("request_id " + QuoteForMessage(request_id) + " was used for another "
                         "campaign (" + **found + "); a retry must send the same campaign, a new "
                         "campaign needs a new request_id");
  }
  v1::SubmitCampaignResponse r;
  r.set_campaign_id(**found);
  r.set_created(false);
  return std::optional<v1::SubmitCampaignResponse>(r);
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
  StatusOr<v1::CampaignSpec> resolved = ResolveRequest(request, who);
  if (!resolved.ok()) return resolved.status();
  const v1::CampaignSpec& spec = *resolved;
  // A retry returns before the (costly) planning.
  StatusOr<std::optional<v1::SubmitCampaignResponse>> retry =
      ExistingRequest(request.request_id(), who, spec);
  if (!retry.ok()) return retry.status();
  if (*retry) return **retry;
  // Validate the whole campaign against this rig before storing anything, within the budget,
  // while the client waits for it: one plan per submitter at a time and at most one per core,
  // so that one submitter's huge campaign holds one slot and nobody else's submission waits
  // behind it while another slot is free.
  const auto budget_end = std::chrono::steady_clock::now() +
                          std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                              std::chrono::duration<double>(options_.plan_budget_s));
  auto gone = [&] { return client_gone && client_gone(); };
  auto over_budget = [&] { return std::chrono::steady_clock::now() > budget_end; };
  const Status too_long = ResourceExhausted(
      "checking the campaign's plan (every leg command of every point) takes more than " +
      FormatNumber(options_.plan_budget_s) + " s; split it into smaller campaigns");
  {
    std::unique_lock<std::mutex> lock(plan_mutex_);
    const size_t slots = std::max(1u, std::thread::hardware_concurrency());
    while (planning_.count(who.name) != 0 || planning_.size() >= slots) {
      if (gone()) return Status(StatusCode::kCancelled, "the client went away");
      if (over_budget()) return too_long;
      plan_cv_.wait_for(lock, std::chrono::milliseconds(20));
    }
    planning_.insert(who.name);
  }
  struct PlanSlot {  // given back however planning ends
    Scheduler* s;
    const std::string& submitter;
    ~PlanSlot() {
      {
        std::lock_guard<std::mutex> lock(s->plan_mutex_);
        s->planning_.erase(submitter);
      }
      s->plan_cv_.notify_all();
    }
  };
  StatusOr<rig::Campaign> plan = [&] {
    const PlanSlot slot{this, who.name};
    return PlanCampaign(spec, rig_->Capabilities().geometry, options_.bounds,
                        [&] { return gone() || over_budget(); });
  }();
  if (plan.status().code() == StatusCode::kCancelled) {
    return gone() ? Status(StatusCode::kCancelled, "the client went away") : too_long;
  }
  if (!plan.ok()) return plan.status();

  v1::Campaign c;
  c.set_campaign_id(NewCampaignId());
  c.set_rig_id(options_.rig_id);
  c.set_request_id(request.request_id());
  c.set_name(spec.name());
  c.set_state(v1::CAMPAIGN_STATE_QUEUED);
  c.set_submitter(who.name);
  c.set_submitted_unix_s(NowUnix());
  c.set_runs_total(static_cast<int>(plan->points.size()) * plan->replicates);
  c.set_pacing(spec.pacing() == v1::PACING_UNSPECIFIED ? options_.default_pacing : spec.pacing());
  c.set_priority(spec.priority());
  *c.mutable_spec() = spec;
  {
    // Admission is atomic: the request-id check, the count and the insert see one another.
    std::lock_guard<std::mutex> admit(admission_mutex_);
    retry = ExistingRequest(request.request_id(), who, spec);
    if (!retry.ok()) return retry.status();
    if (*retry) return **retry;
    if (who.max_active > 0) {
      StatusOr<int> active = store_->CountActive(options_.rig_id, who.name);
      if (!active.ok()) return active.status();
      if (*active >= who.max_active) {
        return ResourceExhausted(QuoteForMessage(who.name) + " already has " +
                                 std::to_string(*active) + " campaigns queued or running (limit " +
                                 std::to_string(who.max_active) + "); wait for one to end");
      }
    }
    CONELAB_RETURN_IF_ERROR(store_->InsertCampaign(c));
  }
  dds_->PublishEvent(c.campaign_id(), -1, "campaign_queued", "{}");
  wake_.notify_all();
  v1::SubmitCampaignResponse r;
  r.set_campaign_id(c.campaign_id());
  r.set_created(true);
  StatusOr<std::vector<std::string>> queue = store_->QueuedCampaigns(options_.rig_id);
  if (queue.ok()) {
    for (size_t i = 0; i < queue->size(); ++i) {
      if ((*queue)[i] == c.campaign_id()) r.set_queue_position(static_cast<int>(i));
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
                              v1::CampaignState_Name(c->state()) + ")");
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
    v1::CampaignEvent e;
    *e.mutable_campaign_finished() = *c;
    watchers_.Broadcast(campaign_id, e);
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
    RetryPending();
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
  std::fprintf(stderr, "conelab-rigd: %s\n", message.c_str());
  (void)store_->DropPendingTraces();
  LatchFault(message + "; the rig holds until a reset");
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
  Persist(*c);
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

  StatusOr<rig::Campaign> plan = PlanCampaign(c.spec(), rig_->Capabilities().geometry, options_.bounds,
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
    LatchStorageError(s);
    finish(v1::CAMPAIGN_STATE_FAILED, "starting failed: " + s.message());
    return;
  }
  CampaignEvents events(id, &watchers_, dds_);
  events.Started();
  const bool realtime = c.pacing() == v1::PACING_REALTIME;
  const RealtimePriority priority(realtime ? options_.realtime_priority : 0);
  Execution execution(this, &c, &events, realtime);
  rig::RunOptions run;
  run.skip = *std::move(done);
  run.stop = rig::StopToken(&point_stop_);
  const StatusOr<rig::CampaignResult> ran = rig::RunCampaign(*rig_, *plan, run, &execution);
  // CANCELLED is a stop the executor asked for; anything else is the campaign's failure.
  if (!ran.ok() && (ran.status().code() != StatusCode::kCancelled || !point_stop_.load())) {
    finish(v1::CAMPAIGN_STATE_FAILED, ran.status().message());
    return;
  }
  if (cancel_running_.load()) {
    finish(v1::CAMPAIGN_STATE_CANCELLED, "cancelled; " + std::to_string(c.runs_done()) + " of " +
                                             std::to_string(c.runs_total()) + " runs kept");
  } else if (point_stop_.load()) {
    if (c.spec().on_interrupt() == v1::INTERRUPT_POLICY_MARK_INTERRUPTED) {
      finish(v1::CAMPAIGN_STATE_INTERRUPTED, "interrupted by a server stop; on_interrupt asks not "
                                             "to resume (" + std::to_string(c.runs_done()) +
                                             " runs kept)");
    } else {
      finish(v1::CAMPAIGN_STATE_QUEUED, "interrupted by a server stop; resumes at the next start");
    }
  } else {
    // Statistics of every point (again): a crash between a point's last run and its statistics
    // must not leave them missing after the resume.
    SummarizeStored(id, std::nullopt);
    finish(v1::CAMPAIGN_STATE_FINISHED, "");
  }
}

void Scheduler::SummarizeStored(const std::string& id, std::optional<int> point_index) {
  StatusOr<v1::CampaignResults> stored = store_->Results(id);
  if (!stored.ok()) return;
  for (v1::PointResult p : stored->points()) {
    if (point_index && p.point_index() != *point_index) continue;
    SummarizePoint(&p);
    (void)store_->InsertStatistics(id, p.point_index(), {p.stats().begin(), p.stats().end()});
  }
}

// ---- Execution: one campaign's runs, as the runner reports them ----

Scheduler::Execution::Execution(Scheduler* scheduler, v1::Campaign* campaign,
                                CampaignEvents* events, bool realtime)
    : scheduler_(scheduler), campaign_(campaign), events_(events), realtime_(realtime) {}

rig::PointObserver Scheduler::Execution::Starting(int point_index, int replicate,
                                                  const rig::PlannedPoint& planned) {
  Scheduler& s = *scheduler_;
  const std::string& id = campaign_->campaign_id();
  s.point_index_.store(point_index);
  events_->RunStarted(point_index, replicate, campaign_->runs_done(), campaign_->runs_total());
  recorder_.emplace(s.store_, id, point_index, replicate, s.options_.trace_decimation);
  pacer_.emplace(s.rig_->Capabilities().servo_rate_hz, &s.pacing_);
  cycle_ = 0;
  q_PS_ = MountRotation(planned.point.motion);
  q_BP_actual_ = Eigen::Quaterniond::Identity();
  const int dds_every = realtime_ ? s.options_.dds_decimation : s.options_.fast_dds_decimation;
  rig::PointObserver observer;
  observer.on_cycle = [this, &s, &id, point_index, dds_every](const rig::CycleSample& sample) {
    recorder_->AddCycle(sample);
    q_BP_actual_ = sample.actual.q_BP;
    if (cycle_++ % dds_every == 0) s.dds_->PublishCycle(id, point_index, sample);
    if (realtime_) pacer_->Cycle(sample.t_s);
  };
  observer.on_tilt = [this, &s, &id, point_index](const TiltReading& t) {
    recorder_->AddTilt(t);
    // The truth for the sensor frame: the platform's actual pose (this cycle's) and the mount.
    s.dds_->PublishTilt(id, point_index, t, TiltOf(q_BP_actual_ * q_PS_));
  };
  if (s.options_.publish_raw_imu) {
    observer.on_imu = [&s, &id, point_index](const ImuSample& m) {
      s.dds_->PublishImu(id, point_index, m);
    };
  }
  return observer;
}

Status Scheduler::Execution::Finished(const rig::PlannedPoint& run_point,
                                      const rig::PointResult& result,
                                      const rig::CampaignProgress& progress) {
  Scheduler& s = *scheduler_;
  const int index = progress.point_index, r = progress.replicate;
  storage::RunRecord run;
  run.campaign_id = campaign_->campaign_id();
  run.point = PointHeaderMessage(index, run_point.point.motion);
  run.replicate = r;
  run.seed = run_point.seed;
  run.simulated_s = result.simulated_s;
  if (result.roll) run.axes.push_back(AxisResultMessage("roll", r, *result.roll));
  if (result.pitch) run.axes.push_back(AxisResultMessage("pitch", r, *result.pitch));
  run.traces = recorder_->Finish();
  recorder_.reset();
  if (const Status stored = s.store_->InsertRun(run); !stored.ok()) {
    // Nothing of the run was written (one transaction); the campaign ends FAILED.
    s.LatchStorageError(stored);
    events_->StorageError(index);
    return Status(stored.code(), "storing point " + std::to_string(index) + ", replicate " +
                                     std::to_string(r) + " failed: " + stored.message());
  }
  campaign_->set_runs_done(progress.runs_done);
  (void)s.store_->UpdateCampaign(*campaign_);
  // Replicate statistics once every replicate of the point is in.
  if (progress.point_complete) s.SummarizeStored(campaign_->campaign_id(), index);
  events_->RunFinished(index, r, progress.runs_done, progress.runs_total, run.axes);
  return Status::Ok();
}

void Scheduler::Execution::Failed(int point_index, int replicate, const Status& error) {
  (void)replicate;
  recorder_.reset();
  (void)scheduler_->store_->DropPendingTraces();  // the run is not stored: nor is what it streamed
  if (error.code() == StatusCode::kAborted) {
    // The watchdog stopped the platform: latch the fault until an operator resets it.
    scheduler_->LatchFault(error.message());
    events_->Fault(point_index);
  }
}

}  // namespace conelab::server
