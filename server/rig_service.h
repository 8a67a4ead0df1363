// The gRPC RigService of conelab-rigd (proto/conelab/v1/rig_service.proto) over the scheduler and
// the store. Handlers never throw; every failure is a grpc::Status naming the field or id.
#pragma once

#include <atomic>
#include <condition_variable>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "conelab/v1/rig_service.grpc.pb.h"
#include "server/auth.h"
#include "server/scheduler.h"
#include "storage/campaign_store.h"

namespace conelab::server {

struct ServiceLimits {
  int max_queued_per_submitter = 20;  // admins are exempt
  int max_watch_streams = 64;
  int max_watch_streams_per_caller = 16;
  int max_watch_backlog = 1000;       // events
  int watch_write_timeout_s = 10;     // a write the client takes no data of for this long ends it
  int max_page_bytes = 1 << 20;       // ListCampaigns
};

class RigServiceImpl final : public v1::RigService::Service {
 public:
  RigServiceImpl(Scheduler* scheduler, storage::CampaignStore* store, v1::RigInfo info,
                 Authorizer authorizer = Authorizer({}), ServiceLimits limits = {},
                 const DdsPublisher* dds = nullptr);
  ~RigServiceImpl() override;

  // Ends open watch streams (at shutdown).
  void Shutdown();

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
  // An open watch stream: whose, and since when its current write waits for the client.
  struct WatchSlot {
    grpc::ServerContext* context;
    std::string caller;
    std::atomic<int64_t> writing_since_ns{0};  // steady clock; 0 = not writing
  };
  // Takes a slot for `caller`: RESOURCE_EXHAUSTED past the server's or the caller's limit.
  StatusOr<std::shared_ptr<WatchSlot>> OpenWatch(grpc::ServerContext* context,
                                                 const std::string& caller);
  void CloseWatch(const std::shared_ptr<WatchSlot>& slot);
  // Ends streams whose write has waited longer than watch_write_timeout_s (a client whose
  // HTTP/2 window stays closed): their slots come free.
  void ReapStalledWatches();

  Scheduler* scheduler_;
  storage::CampaignStore* store_;
  v1::RigInfo info_;
  Authorizer authorizer_;
  ServiceLimits limits_;
  const DdsPublisher* dds_;
  std::atomic<bool> shutting_down_{false};
  std::atomic<int> watch_streams_{0};
  std::mutex watch_mutex_;
  std::condition_variable watch_cv_;
  std::vector<std::shared_ptr<WatchSlot>> watches_;  // guarded by watch_mutex_
  bool reaper_stop_ = false;                         // guarded by watch_mutex_
  std::thread reaper_;
};

}  // namespace conelab::server
