#include "server/rig_service.h"

#include "server/grpc_status.h"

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

grpc::Status RigServiceImpl::GetRigInfo(grpc::ServerContext*, const v1::GetRigInfoRequest*,
                                        v1::RigInfo* response) {
  *response = info_;
  response->set_queued(scheduler_->queued());
  response->set_running_campaign_id(scheduler_->running_campaign());
  response->set_fault(scheduler_->fault());
  return grpc::Status::OK;
}

grpc::Status RigServiceImpl::ResetFaults(grpc::ServerContext* context, const v1::ResetFaultsRequest*,
                                         v1::RigInfo* response) {
  scheduler_->ResetFaults();
  return GetRigInfo(context, nullptr, response);
}

grpc::Status RigServiceImpl::SubmitCampaign(grpc::ServerContext* context,
                                            const v1::SubmitCampaignRequest* request,
                                            v1::SubmitCampaignResponse* response) {
  // Who submitted: the peer for now (authenticated identities come with tokens).
  return Reply(scheduler_->Submit(*request, context->peer()), response);
}

grpc::Status RigServiceImpl::GetCampaign(grpc::ServerContext*, const v1::GetCampaignRequest* request,
                                         v1::Campaign* response) {
  if (grpc::Status s = RequireId(request->campaign_id()); !s.ok()) return s;
  return Reply(store_->GetCampaign(request->campaign_id()), response);
}

grpc::Status RigServiceImpl::ListCampaigns(grpc::ServerContext*,
                                           const v1::ListCampaignsRequest* request,
                                           v1::ListCampaignsResponse* response) {
  if (request->page_size() < 0) {
    return grpc::Status(grpc::StatusCode::INVALID_ARGUMENT, "page_size must be >= 0");
  }
  return Reply(store_->ListCampaigns(*request), response);
}

grpc::Status RigServiceImpl::CancelCampaign(grpc::ServerContext*,
                                            const v1::CancelCampaignRequest* request,
                                            v1::Campaign* response) {
  if (grpc::Status s = RequireId(request->campaign_id()); !s.ok()) return s;
  return Reply(scheduler_->Cancel(request->campaign_id()), response);
}

grpc::Status RigServiceImpl::WatchCampaign(grpc::ServerContext* context,
                                           const v1::WatchCampaignRequest* request,
                                           grpc::ServerWriter<v1::CampaignEvent>* writer) {
  if (grpc::Status s = RequireId(request->campaign_id()); !s.ok()) return s;
  StatusOr<std::shared_ptr<EventQueue>> queue = scheduler_->Watch(request->campaign_id());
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
      if ((*queue)->closed()) break;
      continue;
    }
    if (!writer->Write(event)) break;
    if (event.has_campaign_finished()) break;
  }
  scheduler_->Unwatch(request->campaign_id(), *queue);
  return result;
}

grpc::Status RigServiceImpl::GetCampaignResults(grpc::ServerContext*,
                                                const v1::GetCampaignResultsRequest* request,
                                                v1::CampaignResults* response) {
  if (grpc::Status s = RequireId(request->campaign_id()); !s.ok()) return s;
  return Reply(store_->Results(request->campaign_id()), response);
}

grpc::Status RigServiceImpl::GetPointTrace(grpc::ServerContext*,
                                           const v1::GetPointTraceRequest* request,
                                           v1::PointTrace* response) {
  if (grpc::Status s = RequireId(request->campaign_id()); !s.ok()) return s;
  if (request->point_index() < 0 || request->replicate() < 0 || request->decimation() < 0) {
    return grpc::Status(grpc::StatusCode::INVALID_ARGUMENT,
                        "point_index, replicate and decimation must be >= 0");
  }
  return Reply(store_->Trace(*request), response);
}

}  // namespace conelab::server
