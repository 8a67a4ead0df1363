#include "clients/cpp/client/rig_client.h"

#include <grpcpp/grpcpp.h>

namespace conelab::client {

Status FromGrpc(const grpc::Status& s, const std::string& target) {
  if (s.ok()) return Status::Ok();
  std::string message = s.error_message();
  if (s.error_code() == grpc::StatusCode::UNAVAILABLE) {
    message = "rig server " + target + " unavailable: " + message;
  } else if (s.error_code() == grpc::StatusCode::DEADLINE_EXCEEDED) {
    message = "rig server " + target + " did not answer in time";
  }
  return Status(static_cast<StatusCode>(static_cast<int>(s.error_code())), message);
}

RigClient::RigClient(const std::string& target, std::chrono::milliseconds deadline)
    : target_(target), deadline_(deadline) {
  grpc::ChannelArguments args;
  args.SetMaxReceiveMessageSize(64 << 20);
  stub_ = v1::RigService::NewStub(
      grpc::CreateCustomChannel(target, grpc::InsecureChannelCredentials(), args));
}

void RigClient::Prepare(grpc::ClientContext* context) const {
  context->set_deadline(std::chrono::system_clock::now() + deadline_);
}

namespace {
template <typename Response, typename Call>
StatusOr<Response> Unary(const std::string& target, Call call) {
  Response response;
  const grpc::Status s = call(&response);
  if (!s.ok()) return FromGrpc(s, target);
  return response;
}
}  // namespace

StatusOr<v1::RigInfo> RigClient::Info() {
  return Unary<v1::RigInfo>(target_, [&](v1::RigInfo* r) {
    grpc::ClientContext c;
    Prepare(&c);
    return stub_->GetRigInfo(&c, v1::GetRigInfoRequest(), r);
  });
}

StatusOr<v1::RigInfo> RigClient::ResetFaults() {
  return Unary<v1::RigInfo>(target_, [&](v1::RigInfo* r) {
    grpc::ClientContext c;
    Prepare(&c);
    return stub_->ResetFaults(&c, v1::ResetFaultsRequest(), r);
  });
}

StatusOr<v1::SubmitCampaignResponse> RigClient::Submit(const v1::SubmitCampaignRequest& request) {
  return Unary<v1::SubmitCampaignResponse>(target_, [&](v1::SubmitCampaignResponse* r) {
    grpc::ClientContext c;
    Prepare(&c);
    return stub_->SubmitCampaign(&c, request, r);
  });
}

StatusOr<v1::Campaign> RigClient::Get(const std::string& id) {
  return Unary<v1::Campaign>(target_, [&](v1::Campaign* r) {
    grpc::ClientContext c;
    Prepare(&c);
    v1::GetCampaignRequest request;
    request.set_campaign_id(id);
    return stub_->GetCampaign(&c, request, r);
  });
}

StatusOr<v1::ListCampaignsResponse> RigClient::List(const v1::ListCampaignsRequest& request) {
  return Unary<v1::ListCampaignsResponse>(target_, [&](v1::ListCampaignsResponse* r) {
    grpc::ClientContext c;
    Prepare(&c);
    return stub_->ListCampaigns(&c, request, r);
  });
}

StatusOr<v1::Campaign> RigClient::Cancel(const std::string& id) {
  return Unary<v1::Campaign>(target_, [&](v1::Campaign* r) {
    grpc::ClientContext c;
    Prepare(&c);
    v1::CancelCampaignRequest request;
    request.set_campaign_id(id);
    return stub_->CancelCampaign(&c, request, r);
  });
}

Status RigClient::Watch(const std::string& id,
                        const std::function<bool(const v1::CampaignEvent&)>& on_event) {
  grpc::ClientContext c;
  v1::WatchCampaignRequest request;
  request.set_campaign_id(id);
  std::unique_ptr<grpc::ClientReader<v1::CampaignEvent>> reader = stub_->WatchCampaign(&c, request);
  v1::CampaignEvent event;
  bool stopped = false;
  while (reader->Read(&event)) {
    if (!on_event(event)) {
      stopped = true;
      c.TryCancel();
      break;
    }
  }
  const grpc::Status s = reader->Finish();
  if (stopped) return Status::Ok();
  return FromGrpc(s, target_);
}

StatusOr<v1::Campaign> RigClient::Wait(const std::string& id) {
  v1::Campaign ended;
  bool found = false;
  const Status s = Watch(id, [&](const v1::CampaignEvent& e) {
    if (e.has_campaign_finished()) {
      ended = e.campaign_finished();
      found = true;
      return false;
    }
    return true;
  });
  if (!s.ok()) return s;
  if (!found) return Get(id);
  return ended;
}

StatusOr<v1::CampaignResults> RigClient::Results(const std::string& id) {
  return Unary<v1::CampaignResults>(target_, [&](v1::CampaignResults* r) {
    grpc::ClientContext c;
    Prepare(&c);
    v1::GetCampaignResultsRequest request;
    request.set_campaign_id(id);
    return stub_->GetCampaignResults(&c, request, r);
  });
}

StatusOr<v1::PointTrace> RigClient::Trace(const v1::GetPointTraceRequest& request) {
  return Unary<v1::PointTrace>(target_, [&](v1::PointTrace* r) {
    grpc::ClientContext c;
    Prepare(&c);
    return stub_->GetPointTrace(&c, request, r);
  });
}

}  // namespace conelab::client
