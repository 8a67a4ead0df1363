#include "server/rig_service.h"

#include "server/grpc_status.h"
#include "server/token.h"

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
  response->set_role(std::string(RoleName(caller->role)));
  return grpc::Status::OK;
}

grpc::Status RigServiceImpl::ResetFaults(grpc::ServerContext* context, const v1::ResetFaultsRequest*,
                                         v1::RigInfo* response) {
  CONELAB_AUTHORIZE(caller, context, ROLE_OPERATOR, "ResetFaults");
  scheduler_->ResetFaults();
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
  return Reply(scheduler_->Submit(*request, who), response);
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
  return Reply(store_->ListCampaigns(*request), response);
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
  if (watch_streams_.fetch_add(1) >= limits_.max_watch_streams) {
    watch_streams_.fetch_sub(1);
    return grpc::Status(grpc::StatusCode::RESOURCE_EXHAUSTED,
                        "too many watch streams open (limit " +
                            std::to_string(limits_.max_watch_streams) + "); poll GetCampaign instead");
  }
  struct Release {
    std::atomic<int>* count;
    ~Release() { count->fetch_sub(1); }
  } release{&watch_streams_};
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
    if (!(*queue)->Pop(&event, 100)) {
      if ((*queue)->overflowed()) {
        result = grpc::Status(grpc::StatusCode::RESOURCE_EXHAUSTED,
                              "this watcher fell " + std::to_string(limits_.max_watch_backlog) +
                                  " events behind and was dropped; watch again for a fresh snapshot");
        break;
      }
      if ((*queue)->closed()) break;
      continue;
    }
    if (!writer->Write(event)) break;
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
  return Reply(store_->Trace(*request), response);
}

#undef CONELAB_AUTHORIZE

}  // namespace conelab::server
