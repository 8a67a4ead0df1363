// The dashboard of conelab-rigd and conelab-labd over HTTP (--http ADDR): the pages (server/web/,
// embedded at build time with the pinned plotting library) and the JSON they draw from under
// /api/, each answer a RigService or LabService call made through the server's in-process
// channel with the request's bearer token (Authorization header) as its metadata — so every
// role check is the gRPC service's own, and the JSON is the response message's (proto field
// names). docs/api.md lists the routes.
//
// GET  /api/server                     {"kind": "rig" | "lab"}: which routes follow
// rig: GET  /api/rig                   GetRigInfo
//      GET  /api/campaigns?state=&name=&page_size=&page_token=   ListCampaigns
//      GET  /api/campaigns/ID           GetCampaign
//      GET  /api/campaigns/ID/results   GetCampaignResults
//      POST /api/campaigns/ID/cancel    CancelCampaign (operator)
// both: GET  /api/campaigns/ID/figures   the view point_figures of the campaign   (viewer, as
//      GET  /api/devices                device_trends' devices                    the service
//      GET  /api/trends?device_serial=S[&quantity=Q]  device_trends of one device  says)
// both: GET  /api/live?rig_id=R&max_hz=N  server-sent events: each rig's latest pose, legs and
//                                          tilt from the DDS streams, at most N (1-20, default
//                                          10) a second (viewer; at most 4 at once)
// lab: GET  /api/rigs                  ListRigs
//      GET  /api/campaigns             ListLabCampaigns
//      GET  /api/campaigns/ID           GetLabCampaign
//      GET  /api/campaigns/ID/results   GetLabCampaignResults
//      POST /api/campaigns/ID/cancel    CancelLabCampaign (operator)
// Errors: {"error": "NOT_FOUND", "message": ...} with the HTTP status of the gRPC code.
#pragma once

#include <atomic>
#include <memory>
#include <string>
#include <thread>

#include <grpcpp/grpcpp.h>

#include "conelab/v1/config.pb.h"
#include "core/common/status.h"

namespace httplib {
class Server;
}

namespace conelab::server {

class LiveFeed;

class HttpGateway {
 public:
  // Listens on `listen` (HOST:PORT, port 0 picks one) and serves until destroyed. Plain HTTP
  // (no TLS): INVALID_ARGUMENT for an address that is not loopback.
  enum class Kind { kRig, kLab };
  struct Options {
    Kind kind = Kind::kRig;
    // The server's SQLite file (a rig's store, a lab's), whose public views (docs/sql.md) the
    // figures, devices and trends routes read; empty: no such routes.
    std::string db_path;
    // The DDS streams for /api/live (server/live_feed.h); null: no live view.
    LiveFeed* live = nullptr;
    // The rig /api/live shows without a rig_id parameter (a rig server: itself); empty: every rig.
    std::string live_rig_id;
    // The server's TLS (cert_file, key_file, client_ca_file): HTTPS on any address, with client
    // certificates when it has a client CA. Null or no certificate: plain HTTP, loopback only.
    const v1::TlsConfig* tls = nullptr;
  };
  static StatusOr<std::unique_ptr<HttpGateway>> Start(const std::string& listen,
                                                      std::shared_ptr<grpc::Channel> channel,
                                                      const Options& options);
  ~HttpGateway();
  int port() const { return port_; }
  bool https() const { return https_; }
  // "http listening on HOST:PORT" or "https listening on HOST:PORT".
  std::string ListeningLine(const std::string& listen) const;

 private:
  HttpGateway() = default;
  std::unique_ptr<httplib::Server> http_;
  std::shared_ptr<std::atomic<bool>> stopping_ = std::make_shared<std::atomic<bool>>(false);
  std::thread thread_;
  int port_ = 0;
  bool https_ = false;
};

}  // namespace conelab::server
