#include "server/rig_service.h"

#include <algorithm>
#include <chrono>

#include <spdlog/spdlog.h>

#include "core/common/format.h"
#include "server/grpc_status.h"
#include "auth/token.h"

namespace conelab::server {
namespace {

grpc::Status RequireId(const std::string& id) {
  if (id.empty()) return grpc::Status(grpc::StatusCode::INVALID_ARGUMENT, "campaign_id is required");
  if (id.size() > 64) {
    return grpc::Status(grpc::StatusCode::INVALID_ARGUMENT, "campaign_id is at most 64 characters");
  }
  return grpc::Status::OK;
}

template <typename T>
grpc::Status Reply(StatusOr<T> result, T* response) {
  if (!result.ok()) return ToGrpcStatus(result.status());
  *response = *std::move(result);
  return grpc::Status::OK;
}

}  // namespace

RigServiceImpl::RigServiceImpl(Scheduler* scheduler, storage::CampaignStore* store,
                               v1::RigInfo info, Authorizer authorizer, ServiceLimits limits,
                               const DdsPublisher* dds)
    : scheduler_(scheduler), store_(store), info_(std::move(info)),
      authorizer_(std::move(authorizer)), limits_(limits), dds_(dds) {
  reaper_ = std::thread([this] { ReapStalledWatches(); });
}

RigServiceImpl::~RigServiceImpl() {
  {
    std::lock_guard<std::mutex> lock(watch_mutex_);
    reaper_stop_ = true;
  }
  watch_cv_.notify_all();
  if (reaper_.joinable()) reaper_.join();
}

void RigServiceImpl::Shutdown() { shutting_down_.store(true); }

StatusOr<std::shared_ptr<RigServiceImpl::WatchSlot>> RigServiceImpl::OpenWatch(
    grpc::ServerContext* context, const std::string& caller) {
  std::lock_guard<std::mutex> lock(watch_mutex_);
  // A stream its client cancelled holds no slot, even before its handler has noticed.
  const auto live = std::count_if(watches_.begin(), watches_.end(),
                                  [](const auto& w) { return !w->context->IsCancelled(); });
  if (live >= limits_.max_watch_streams) {
    return ResourceExhausted("too many watch streams open (limit " +
                             std::to_string(limits_.max_watch_streams) +
                             "); poll GetCampaign instead");
  }
  const auto mine = std::count_if(watches_.begin(), watches_.end(), [&](const auto& w) {
    return w->caller == caller && !w->context->IsCancelled();
  });
  if (mine >= limits_.max_watch_streams_per_caller) {
    return ResourceExhausted(QuoteForMessage(caller) + " has " + std::to_string(mine) +
                             " watch streams open (limit " +
                             std::to_string(limits_.max_watch_streams_per_caller) +
                             " per caller); close one or poll GetCampaign");
  }
  auto slot = std::make_shared<WatchSlot>();
  slot->context = context;
  slot->caller = caller;
  watches_.push_back(slot);
  watch_streams_.store(static_cast<int>(watches_.size()));
  return slot;
}

void RigServiceImpl::CloseWatch(const std::shared_ptr<WatchSlot>& slot) {
  std::lock_guard<std::mutex> lock(watch_mutex_);
  watches_.erase(std::remove(watches_.begin(), watches_.end(), slot), watches_.end());
  watch_streams_.store(static_cast<int>(watches_.size()));
}

void RigServiceImpl::ReapStalledWatches() {
  const int64_t timeout_ns = int64_t{1000000000} * limits_.watch_write_timeout_s;
  std::unique_lock<std::mutex> lock(watch_mutex_);
  while (!watch_cv_.wait_for(lock, std::chrono::milliseconds(250), [&] { return reaper_stop_; })) {
    const int64_t now_ns = std::chrono::duration_cast<std::chrono::nanoseconds>(
                               std::chrono::steady_clock::now().time_since_epoch())
                               .count();
    for (const std::shared_ptr<WatchSlot>& w : watches_) {
      const int64_t since = w->writing_since_ns.load();
      // Cancelling the call fails the blocked Write; the handler then frees the slot.
      if (since != 0 && now_ns - since > timeout_ns) w->context->TryCancel();
    }
  }
}

// The caller of the handler, or the handler returns the refusal.
#define CONELAB_AUTHORIZE(caller, context, role, call)                            \
  StatusOr<Caller> caller = authorizer_.Check(*(context), v1::role, call);        \
  if (!caller.ok()) return ToGrpcStatus(caller.status())

grpc::Status RigServiceImpl::GetRigInfo(grpc::ServerContext* context, const v1::GetRigInfoRequest*,
                                        v1::RigInfo* response) {
  CONELAB_AUTHORIZE(caller, context, ROLE_VIEWER, "GetRigInfo");
  *response = info_;
  response->set_queued(scheduler_->queued());
  response->set_running_campaign_id(scheduler_->running_campaign());
  response->set_running_point_index(response->running_campaign_id().empty() ? -1 : scheduler_->running_point());
  response->set_fault(scheduler_->fault());
  response->set_storage_error(scheduler_->storage_error());
  const Scheduler::Timing timing = scheduler_->realtime_timing();
  v1::RigCounters* counters = response->mutable_counters();
  counters->set_realtime_cycles(timing.cycles);
  counters->set_realtime_late_cycles(timing.late_cycles);
  counters->set_realtime_max_lag_s(timing.max_lag_s);
  if (dds_ != nullptr) {
    counters->set_dds_published(static_cast<int64_t>(dds_->published()));
    counters->set_dds_dropped(static_cast<int64_t>(dds_->dropped()));
  }
  return grpc::Status::OK;
}

grpc::Status RigServiceImpl::WhoAmI(grpc::ServerContext* context, const v1::WhoAmIRequest*,
                                    v1::WhoAmIResponse* response) {
  CONELAB_AUTHORIZE(caller, context, ROLE_VIEWER, "WhoAmI");
  response->set_name(caller->name);
  response->set_role(std::string(auth::RoleName(caller->role)));
  return grpc::Status::OK;
}

grpc::Status RigServiceImpl::ResetFaults(grpc::ServerContext* context, const v1::ResetFaultsRequest*,
                                         v1::RigInfo* response) {
  CONELAB_AUTHORIZE(caller, context, ROLE_OPERATOR, "ResetFaults");
  const std::string latched = scheduler_->fault();
  scheduler_->ResetFaults();
  spdlog::warn("faults reset by {}{}", caller->name, latched.empty() ? " (none latched)" : " (was: " + latched + ")");
  return GetRigInfo(context, nullptr, response);
}

grpc::Status RigServiceImpl::SubmitCampaign(grpc::ServerContext* context,
                                            const v1::SubmitCampaignRequest* request,
                                            v1::SubmitCampaignResponse* response) {
  CONELAB_AUTHORIZE(caller, context, ROLE_OPERATOR, "SubmitCampaign");
  Submitter who;
  who.name = caller->name;
  who.admin = caller->role == v1::ROLE_ADMIN;
  who.max_active = who.admin ? 0 : limits_.max_queued_per_submitter;
  return Reply(scheduler_->Submit(*request, who, [context] { return context->IsCancelled(); }),
               response);
}

grpc::Status RigServiceImpl::GetCampaign(grpc::ServerContext* context,
                                         const v1::GetCampaignRequest* request,
                                         v1::Campaign* response) {
  CONELAB_AUTHORIZE(caller, context, ROLE_VIEWER, "GetCampaign");
  if (grpc::Status s = RequireId(request->campaign_id()); !s.ok()) return s;
  if (std::optional<v1::Campaign> newer = scheduler_->Unpersisted(request->campaign_id())) {
    *response = *newer;  // ended while the store refused writes
    return grpc::Status::OK;
  }
  return Reply(store_->GetCampaign(request->campaign_id()), response);
}

grpc::Status RigServiceImpl::ListCampaigns(grpc::ServerContext* context,
                                           const v1::ListCampaignsRequest* request,
                                           v1::ListCampaignsResponse* response) {
  CONELAB_AUTHORIZE(caller, context, ROLE_VIEWER, "ListCampaigns");
  if (request->page_size() < 0) {
    return grpc::Status(grpc::StatusCode::INVALID_ARGUMENT, "page_size must be >= 0");
  }
  storage::CampaignQuery query;
  query.states.assign(request->states().begin(), request->states().end());
  query.name_contains = request->name_contains();
  query.campaign_id_prefix = request->campaign_id_prefix();
  query.submitter = request->submitter();
  query.device_serial = request->device_serial();
  query.device = request->device();
  query.submitted_after_unix_s = request->submitted_after_unix_s();
  query.submitted_before_unix_s = request->submitted_before_unix_s();
  query.page_size = request->page_size();
  query.page_token = request->page_token();
  query.max_page_bytes = static_cast<size_t>(limits_.max_page_bytes);
  StatusOr<storage::CampaignPage> page = store_->ListCampaigns(query);
  if (!page.ok()) return ToGrpcStatus(page.status());
  for (v1::Campaign& c : page->campaigns) *response->add_campaigns() = std::move(c);
  response->set_next_page_token(page->next_page_token);
  return grpc::Status::OK;
}

grpc::Status RigServiceImpl::CancelCampaign(grpc::ServerContext* context,
                                            const v1::CancelCampaignRequest* request,
                                            v1::Campaign* response) {
  CONELAB_AUTHORIZE(caller, context, ROLE_OPERATOR, "CancelCampaign");
  if (grpc::Status s = RequireId(request->campaign_id()); !s.ok()) return s;
  if (caller->role != v1::ROLE_ADMIN) {
    StatusOr<v1::Campaign> c = store_->GetCampaign(request->campaign_id());
    if (!c.ok()) return ToGrpcStatus(c.status());
    if (c->submitter() != caller->name) {
      return grpc::Status(grpc::StatusCode::PERMISSION_DENIED,
                          "campaign '" + request->campaign_id() + "' was submitted by '" +
                              c->submitter() + "'; cancelling another's campaign needs the admin role");
    }
  }
  spdlog::info("campaign {} cancel asked by {}", request->campaign_id(), caller->name);
  // Honour the caller's deadline while the running point ramps home (at most 30 s).
  const auto latest = std::chrono::system_clock::now() + std::chrono::seconds(30);
  return Reply(scheduler_->Cancel(request->campaign_id(), std::min(context->deadline(), latest)),
               response);
}

grpc::Status RigServiceImpl::WatchCampaign(grpc::ServerContext* context,
                                           const v1::WatchCampaignRequest* request,
                                           grpc::ServerWriter<v1::CampaignEvent>* writer) {
  CONELAB_AUTHORIZE(caller, context, ROLE_VIEWER, "WatchCampaign");
  if (grpc::Status s = RequireId(request->campaign_id()); !s.ok()) return s;
  // Slots per caller: per token name; without tokens (every caller is "anonymous"), per
  // connection.
  StatusOr<std::shared_ptr<WatchSlot>> slot =
      OpenWatch(context, authorizer_.enabled() ? caller->name : "anonymous@" + context->peer());
  if (!slot.ok()) return ToGrpcStatus(slot.status());
  struct Release {
    RigServiceImpl* service;
    std::shared_ptr<WatchSlot> slot;
    ~Release() { service->CloseWatch(slot); }
  } release{this, *slot};
  StatusOr<std::shared_ptr<EventQueue>> queue = scheduler_->Watch(
      request->campaign_id(), static_cast<size_t>(limits_.max_watch_backlog));
  if (!queue.ok()) return ToGrpcStatus(queue.status());
  grpc::Status result = grpc::Status::OK;
  while (true) {
    if (context->IsCancelled()) break;  // the client went away: nothing changes for the run
    if (shutting_down_.load()) {
      result = grpc::Status(grpc::StatusCode::UNAVAILABLE, "server is shutting down");
      break;
    }
    v1::CampaignEvent event;
    // A short wait: a client that cancels frees its slot within 20 ms.
    if (!(*queue)->Pop(&event, 20)) {
      if ((*queue)->overflowed()) {
        result = grpc::Status(grpc::StatusCode::RESOURCE_EXHAUSTED,
                              "this watcher fell " + std::to_string(limits_.max_watch_backlog) +
                                  " events behind and was dropped; watch again for a fresh snapshot");
        break;
      }
      if ((*queue)->closed()) break;
      continue;
    }
    (*slot)->writing_since_ns.store(std::chrono::duration_cast<std::chrono::nanoseconds>(
                                        std::chrono::steady_clock::now().time_since_epoch())
                                        .count());
    const bool written = writer->Write(event);
    (*slot)->writing_since_ns.store(0);
    if (!written) break;  // the client went away, or its stream stalled and was ended
    if (event.has_campaign_finished()) break;
  }
  scheduler_->Unwatch(request->campaign_id(), *queue);
  return result;
}

grpc::Status RigServiceImpl::GetCampaignResults(grpc::ServerContext* context,
                                                const v1::GetCampaignResultsRequest* request,
                                                v1::CampaignResults* response) {
  CONELAB_AUTHORIZE(caller, context, ROLE_VIEWER, "GetCampaignResults");
  if (grpc::Status s = RequireId(request->campaign_id()); !s.ok()) return s;
  return Reply(store_->Results(request->campaign_id()), response);
}

grpc::Status RigServiceImpl::GetPointTrace(grpc::ServerContext* context,
                                           const v1::GetPointTraceRequest* request,
                                           v1::PointTrace* response) {
  CONELAB_AUTHORIZE(caller, context, ROLE_VIEWER, "GetPointTrace");
  if (grpc::Status s = RequireId(request->campaign_id()); !s.ok()) return s;
  if (request->point_index() < 0 || request->replicate() < 0 || request->decimation() < 0) {
    return grpc::Status(grpc::StatusCode::INVALID_ARGUMENT,
                        "point_index, replicate and decimation must be >= 0");
  }
  storage::TraceQuery query;
  query.campaign_id = request->campaign_id();
  query.point_index = request->point_index();
  query.replicate = request->replicate();
  query.stream = request->stream();
  query.decimation = request->decimation();
  return Reply(store_->Trace(query), response);
}

#undef CONELAB_AUTHORIZE

}  // namespace conelab::server
