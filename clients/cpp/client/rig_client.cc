#include "clients/cpp/client/rig_client.h"

#include "clients/cpp/client/unary.h"

#include <algorithm>

#include <grpcpp/grpcpp.h>

#include <cctype>
#include <cstdlib>
#include <fstream>
#include <sstream>

namespace conelab::client {

Status FromGrpc(const grpc::Status& s, const std::string& target) {
  if (s.ok()) return Status::Ok();
  std::string message = s.error_message();
  if (s.error_code() == grpc::StatusCode::UNAVAILABLE) {
    message = "cannot reach the server at " + target + " (is it running there? TLS needs --ca): " + message;
  } else if (s.error_code() == grpc::StatusCode::DEADLINE_EXCEEDED) {
    message = "server " + target + " did not answer in time";
  }
  return Status(static_cast<StatusCode>(static_cast<int>(s.error_code())), message);
}

namespace {

StatusOr<std::string> ReadFile(const std::string& path, const std::string& what) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return InvalidArgument(what + ": cannot read '" + path + "'");
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

std::string FromEnv(const char* name) {
  const char* v = std::getenv(name);
  return v == nullptr ? "" : v;
}

std::string Trimmed(std::string s) {
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.pop_back();
  size_t i = 0;
  while (i < s.size() && std::isspace(static_cast<unsigned char>(s[i]))) ++i;
  return s.substr(i);
}

}  // namespace

StatusOr<Connection> LoadConnection(const std::string& token_file_in, const std::string& ca_file_in,
                                    const std::string& cert_file_in,
                                    const std::string& key_file_in) {
  Connection c;
  const std::string token_file = token_file_in.empty() ? FromEnv("CONELAB_TOKEN_FILE") : token_file_in;
  if (!token_file.empty()) {
    StatusOr<std::string> t = ReadFile(token_file, "token file");
    if (!t.ok()) return t.status();
    c.token = Trimmed(*t);
    if (c.token.empty()) return InvalidArgument("token file '" + token_file + "' is empty");
  } else {
    c.token = Trimmed(FromEnv("CONELAB_TOKEN"));
  }
  const std::string ca_file = ca_file_in.empty() ? FromEnv("CONELAB_CA") : ca_file_in;
  const std::string cert_file = cert_file_in.empty() ? FromEnv("CONELAB_CERT") : cert_file_in;
  const std::string key_file = key_file_in.empty() ? FromEnv("CONELAB_KEY") : key_file_in;
  if (cert_file.empty() != key_file.empty()) {
    return InvalidArgument("a client certificate needs both --cert and --key");
  }
  if (!cert_file.empty() && ca_file.empty()) {
    return InvalidArgument("a client certificate is for TLS: give the server's CA with --ca");
  }
  if (!ca_file.empty()) {
    StatusOr<std::string> ca = ReadFile(ca_file, "CA file");
    if (!ca.ok()) return ca.status();
    c.ca_pem = *ca;
  }
  if (!cert_file.empty()) {
    StatusOr<std::string> cert = ReadFile(cert_file, "certificate file");
    if (!cert.ok()) return cert.status();
    StatusOr<std::string> key = ReadFile(key_file, "key file");
    if (!key.ok()) return key.status();
    c.cert_pem = *cert;
    c.key_pem = *key;
  }
  return c;
}

std::shared_ptr<grpc::Channel> MakeChannel(const std::string& target, const Connection& connection) {
  grpc::ChannelArguments args;
  args.SetMaxReceiveMessageSize(64 << 20);
  // Keepalive: notice a dead server or path during a long watch (the server permits pings
  // every 10 s; ours are every 30 s).
  args.SetInt(GRPC_ARG_KEEPALIVE_TIME_MS, 30000);
  args.SetInt(GRPC_ARG_KEEPALIVE_TIMEOUT_MS, 10000);
  args.SetInt(GRPC_ARG_KEEPALIVE_PERMIT_WITHOUT_CALLS, 1);
  // Reconnect within seconds of a server's return (gRPC's default backoff grows to 120 s: a lab
  // would not see a restarted rig for minutes).
  args.SetInt(GRPC_ARG_INITIAL_RECONNECT_BACKOFF_MS, 250);
  args.SetInt(GRPC_ARG_MIN_RECONNECT_BACKOFF_MS, 250);
  args.SetInt(GRPC_ARG_MAX_RECONNECT_BACKOFF_MS, 2000);
  std::shared_ptr<grpc::ChannelCredentials> credentials;
  if (connection.ca_pem.empty()) {
    credentials = grpc::InsecureChannelCredentials();
  } else {
    grpc::SslCredentialsOptions tls;
    tls.pem_root_certs = connection.ca_pem;
    tls.pem_cert_chain = connection.cert_pem;
    tls.pem_private_key = connection.key_pem;
    credentials = grpc::SslCredentials(tls);
    if (!connection.tls_target_name.empty()) {
      args.SetSslTargetNameOverride(connection.tls_target_name);
    }
  }
  return grpc::CreateCustomChannel(target, credentials, args);
}

RigClient::RigClient(const std::string& target, Connection connection,
                     std::chrono::milliseconds deadline)
    : target_(target), token_(connection.token), deadline_(deadline) {
  stub_ = v1::RigService::NewStub(MakeChannel(target, connection));
}

void RigClient::Prepare(grpc::ClientContext* context) const {
  context->set_deadline(std::chrono::system_clock::now() + deadline_);
  if (!token_.empty()) context->AddMetadata("authorization", "Bearer " + token_);
}

using internal::Unary;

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
    // The server checks the whole plan before it answers, for up to its plan budget (60 s): the
    // client waits longer, so that a long plan ends in the server's verdict, not in a timeout.
    c.set_deadline(std::chrono::system_clock::now() + std::max(deadline_, kSubmitDeadline));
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
  grpc::ClientContext c;  // no deadline: a campaign may run for hours; keepalive watches the path
  if (!token_.empty()) c.AddMetadata("authorization", "Bearer " + token_);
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

StatusOr<v1::WhoAmIResponse> RigClient::WhoAmI() {
  return Unary<v1::WhoAmIResponse>(target_, [&](v1::WhoAmIResponse* r) {
    grpc::ClientContext c;
    Prepare(&c);
    return stub_->WhoAmI(&c, v1::WhoAmIRequest(), r);
  });
}

}  // namespace conelab::client
