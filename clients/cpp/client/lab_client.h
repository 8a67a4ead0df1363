// A small C++ client of conelab-labd (conelab.v1.LabService), as RigClient is of conelab-rigd:
// every call has a deadline and returns a conelab::Status with the server's code and message.
// Thread-safe.
#pragma once

#include <chrono>
#include <memory>
#include <string>

#include "clients/cpp/client/rig_client.h"
#include "conelab/v1/lab_service.grpc.pb.h"

namespace conelab::client {

class LabClient {
 public:
  // Submit's deadline at least: the lab plans the campaign for every candidate rig.
  static constexpr std::chrono::milliseconds kSubmitDeadline{180000};

  explicit LabClient(const std::string& target, const Connection& connection = {},
                     std::chrono::milliseconds deadline = std::chrono::seconds(30));

  const std::string& target() const { return target_; }
  StatusOr<v1::ListRigsResponse> Rigs();
  StatusOr<v1::SubmitLabCampaignResponse> Submit(const v1::SubmitLabCampaignRequest& request);
  StatusOr<v1::LabCampaign> Get(const std::string& campaign_id);
  StatusOr<v1::ListLabCampaignsResponse> List();
  StatusOr<v1::LabCampaign> Cancel(const std::string& campaign_id);
  StatusOr<v1::LabCampaignResults> Results(const std::string& campaign_id);
  StatusOr<v1::LabRig> SetRigState(const v1::SetRigStateRequest& request);
  // Waits up to request.timeout_s() for a free rig (the call's deadline is longer).
  StatusOr<v1::Reservation> Reserve(const v1::ReserveRequest& request);
  StatusOr<v1::Reservation> Renew(const std::string& reservation_id);
  StatusOr<v1::Reservation> Release(const std::string& reservation_id);
  StatusOr<v1::ListHealthChecksResponse> HealthChecks(const std::string& rig_id);
  StatusOr<v1::LabRig> CheckRig(const std::string& rig_id);
  // Polls until the campaign ends (every 0.2 s), calling `progress` with each state seen.
  StatusOr<v1::LabCampaign> Wait(const std::string& campaign_id,
                                 const std::function<void(const v1::LabCampaign&)>& progress = {});

 private:
  void Prepare(grpc::ClientContext* context) const;
  // One unary call with the token and a deadline (`deadline`, or the client's when 0).
  template <typename Response, typename Request>
  StatusOr<Response> Call(
      grpc::Status (v1::LabService::Stub::*method)(grpc::ClientContext*, const Request&, Response*),
      const Request& request, std::chrono::milliseconds deadline = std::chrono::milliseconds(0));
  std::string target_;
  std::string token_;
  std::chrono::milliseconds deadline_;
  std::unique_ptr<v1::LabService::Stub> stub_;
};

}  // namespace conelab::client
