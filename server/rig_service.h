// The gRPC RigService of conelab-rigd (proto/conelab/v1/rig_service.proto) over the scheduler and
// the store. Handlers never throw; every failure is a grpc::Status naming the field or id.
#pragma once

#include <atomic>

#include "conelab/v1/rig_service.grpc.pb.h"
#include "server/auth.h"
#include "server/scheduler.h"
#include "storage/campaign_store.h"

namespace conelab::server {

struct ServiceLimits {
  int max_queued_per_submitter = 20;  // admins are exempt
  int max_watch_streams = 64;
  int max_watch_backlog = 1000;       // events
};

class RigServiceImpl final : public v1::RigService::Service {
 public:
  RigServiceImpl(Scheduler* scheduler, storage::CampaignStore* store, v1::RigInfo info,
                 Authorizer authorizer = Authorizer({}), ServiceLimits limits = {},
                 const DdsPublisher* dds = nullptr)
      : scheduler_(scheduler), store_(store), info_(std::move(info)),
        authorizer_(std::move(authorizer)), limits_(limits), dds_(dds) {}

  // Ends open watch streams (at shutdown).
  void Shutdown() { shutting_down_.store(true); }

  grpc::Status GetRigInfo(grpc::ServerContext*, const v1::GetRigInfoRequest*,
                          v1::RigInfo* response) override;
  grpc::Status SubmitCampaign(grpc::ServerContext*, const v1::SubmitCampaignRequest* request,
                              v1::SubmitCampaignResponse* response) override;
  grpc::Status GetCampaign(grpc::ServerContext*, const v1::GetCampaignRequest* request,
                           v1::Campaign* response) override;
  grpc::Status ListCampaigns(grpc::ServerContext*, const v1::ListCampaignsRequest* request,
                             v1::ListCampaignsResponse* response) override;
  grpc::Status CancelCampaign(grpc::ServerContext*, const v1::CancelCampaignRequest* request,
                              v1::Campaign* response) override;
  grpc::Status WatchCampaign(grpc::ServerContext* context, const v1::WatchCampaignRequest* request,
                             grpc::ServerWriter<v1::CampaignEvent>* writer) override;
  grpc::Status GetCampaignResults(grpc::ServerContext*, const v1::GetCampaignResultsRequest* request,
                                  v1::CampaignResults* response) override;
  grpc::Status GetPointTrace(grpc::ServerContext*, const v1::GetPointTraceRequest* request,
                             v1::PointTrace* response) override;
  grpc::Status ResetFaults(grpc::ServerContext*, const v1::ResetFaultsRequest* request,
                           v1::RigInfo* response) override;
  grpc::Status WhoAmI(grpc::ServerContext*, const v1::WhoAmIRequest* request,
                      v1::WhoAmIResponse* response) override;

  int watch_streams() const { return watch_streams_.load(); }

 private:
  Scheduler* scheduler_;
  storage::CampaignStore* store_;
  v1::RigInfo info_;
  Authorizer authorizer_;
  ServiceLimits limits_;
  const DdsPublisher* dds_;
  std::atomic<bool> shutting_down_{false};
  std::atomic<int> watch_streams_{0};
};

}  // namespace conelab::server
