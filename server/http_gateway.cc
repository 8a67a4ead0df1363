#include "server/http_gateway.h"

#include <httplib.h>

#include <cinttypes>
#include <cmath>
#include <functional>
#include <mutex>
#include <thread>
#include <string_view>

#include <google/protobuf/util/json_util.h>

#include "conelab/v1/lab_service.grpc.pb.h"
#include "core/common/format.h"
#include "conelab/v1/rig_service.grpc.pb.h"
#include "server/config.h"
#include "server/live_feed.h"
#include "server/web_assets.h"
#include "storage/sqlite.h"

namespace conelab::server {
namespace {

int HttpStatusOf(grpc::StatusCode code) {
  switch (code) {
    case grpc::StatusCode::INVALID_ARGUMENT:
    case grpc::StatusCode::OUT_OF_RANGE: return 400;
    case grpc::StatusCode::UNAUTHENTICATED: return 401;
    case grpc::StatusCode::PERMISSION_DENIED: return 403;
    case grpc::StatusCode::NOT_FOUND: return 404;
    case grpc::StatusCode::ALREADY_EXISTS:
    case grpc::StatusCode::FAILED_PRECONDITION:
    case grpc::StatusCode::ABORTED: return 409;
    case grpc::StatusCode::RESOURCE_EXHAUSTED: return 429;
    case grpc::StatusCode::UNAVAILABLE: return 503;
    case grpc::StatusCode::DEADLINE_EXCEEDED: return 504;
    default: return 500;
  }
}

const char* CodeName(grpc::StatusCode code) {
  switch (code) {
    case grpc::StatusCode::INVALID_ARGUMENT: return "INVALID_ARGUMENT";
    case grpc::StatusCode::OUT_OF_RANGE: return "OUT_OF_RANGE";
    case grpc::StatusCode::UNAUTHENTICATED: return "UNAUTHENTICATED";
    case grpc::StatusCode::PERMISSION_DENIED: return "PERMISSION_DENIED";
    case grpc::StatusCode::NOT_FOUND: return "NOT_FOUND";
    case grpc::StatusCode::ALREADY_EXISTS: return "ALREADY_EXISTS";
    case grpc::StatusCode::FAILED_PRECONDITION: return "FAILED_PRECONDITION";
    case grpc::StatusCode::ABORTED: return "ABORTED";
    case grpc::StatusCode::RESOURCE_EXHAUSTED: return "RESOURCE_EXHAUSTED";
    case grpc::StatusCode::UNAVAILABLE: return "UNAVAILABLE";
    case grpc::StatusCode::DEADLINE_EXCEEDED: return "DEADLINE_EXCEEDED";
    default: return "INTERNAL";
  }
}

std::string JsonString(std::string_view text) {
  std::string out = "\"";
  for (const char ch : text) {
    const auto c = static_cast<unsigned char>(ch);
    if (ch == '"' || ch == '\\') {
      out += '\\';
      out += ch;
    } else if (c < 0x20) {
      char escaped[8];
      std::snprintf(escaped, sizeof escaped, "\\u%04x", c);
      out += escaped;
    } else {
      out += ch;
    }
  }
  return out + "\"";
}

void Error(httplib::Response& res, int http, const std::string& code, const std::string& message) {
  res.status = http;
  res.set_content("{\"error\": " + JsonString(code) + ", \"message\": " + JsonString(message) + "}",
                  "application/json");
}

// The context of a service call made for an HTTP request: its deadline, and the request's
// Authorization header as the call's metadata (so the service checks the caller's role).
void ForRequest(const httplib::Request& req, grpc::ClientContext* context) {
  context->set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(30));
  if (req.has_header("Authorization")) context->AddMetadata("authorization", req.get_header_value("Authorization"));
}

// One service call for an HTTP request, the answer as the response message's JSON (proto field
// names, every field).
template <typename Response>
void Answer(const httplib::Request& req, httplib::Response& res,
            const std::function<grpc::Status(grpc::ClientContext*, Response*)>& call) {
  grpc::ClientContext context;
  ForRequest(req, &context);
  Response response;
  const grpc::Status s = call(&context, &response);
  if (!s.ok()) return Error(res, HttpStatusOf(s.error_code()), CodeName(s.error_code()), s.error_message());
  google::protobuf::util::JsonPrintOptions options;
  options.preserve_proto_field_names = true;
  options.always_print_primitive_fields = true;
  std::string json;
  if (!google::protobuf::util::MessageToJsonString(response, &json, options).ok()) {
    return Error(res, 500, "INTERNAL", "the answer does not convert to JSON");
  }
  res.set_header("Cache-Control", "no-store");
  res.set_content(json, "application/json");
}

// A page or a static file, embedded at build time.
void Serve(httplib::Response& res, const std::string& name) {
  const WebAsset* asset = FindWebAsset(name);
  if (asset == nullptr) return Error(res, 404, "NOT_FOUND", "no page " + name);
  res.set_content(std::string(asset->data, asset->size), asset->content_type);
}

// A campaign route's id, an RPC's request with it.
template <typename Request>
Request WithCampaignId(const httplib::Request& req) {
  Request request;
  request.set_campaign_id(req.matches[1]);
  return request;
}

void RigRoutes(httplib::Server& http, std::shared_ptr<v1::RigService::Stub> stub) {
  http.Get("/api/rig", [stub](const httplib::Request& req, httplib::Response& res) {
    Answer<v1::RigInfo>(req, res, [&](grpc::ClientContext* c, v1::RigInfo* r) {
      return stub->GetRigInfo(c, v1::GetRigInfoRequest(), r);
    });
  });
  http.Get("/api/campaigns", [stub](const httplib::Request& req, httplib::Response& res) {
    v1::ListCampaignsRequest request;
    if (req.has_param("state") && !req.get_param_value("state").empty()) {
      std::string name = "CAMPAIGN_STATE_" + req.get_param_value("state");
      for (char& ch : name) ch = static_cast<char>(std::toupper(static_cast<unsigned char>(ch)));
      v1::CampaignState state;
      if (!v1::CampaignState_Parse(name, &state) || state == v1::CAMPAIGN_STATE_UNSPECIFIED) {
        return Error(res, 400, "INVALID_ARGUMENT", "state: queued, running, finished, cancelled, failed or "
                                                   "interrupted, got '" + req.get_param_value("state") + "'");
      }
      request.add_states(state);
    }
    request.set_name_contains(req.get_param_value("name"));
    request.set_submitter(req.get_param_value("submitter"));
    request.set_device_serial(req.get_param_value("device_serial"));
    request.set_device(req.get_param_value("device"));
    for (const char* bound : {"submitted_after_unix_s", "submitted_before_unix_s"}) {
      if (!req.has_param(bound) || req.get_param_value(bound).empty()) continue;
      const std::string text = req.get_param_value(bound);
      char* tail = nullptr;
      const double t = std::strtod(text.c_str(), &tail);
      if (*tail != '\0' || !std::isfinite(t) || t < 0.0) {
        return Error(res, 400, "INVALID_ARGUMENT", std::string(bound) + " must be seconds since 1970, got '" + text + "'");
      }
      if (std::string(bound) == "submitted_after_unix_s") {
        request.set_submitted_after_unix_s(t);
      } else {
        request.set_submitted_before_unix_s(t);
      }
    }
    request.set_page_token(req.get_param_value("page_token"));
    if (req.has_param("page_size")) {
      const std::string text = req.get_param_value("page_size");
      char* tail = nullptr;
      const long size = std::strtol(text.c_str(), &tail, 10);
      if (text.empty() || *tail != '\0' || size < 1 || size > 1000) {
        return Error(res, 400, "INVALID_ARGUMENT", "page_size must be a whole number in [1, 1000], got '" + text + "'");
      }
      request.set_page_size(static_cast<int32_t>(size));
    }
    Answer<v1::ListCampaignsResponse>(req, res, [&](grpc::ClientContext* c, v1::ListCampaignsResponse* r) {
      return stub->ListCampaigns(c, request, r);
    });
  });
  http.Get(R"(/api/campaigns/([^/]+))", [stub](const httplib::Request& req, httplib::Response& res) {
    Answer<v1::Campaign>(req, res, [&](grpc::ClientContext* c, v1::Campaign* r) {
      return stub->GetCampaign(c, WithCampaignId<v1::GetCampaignRequest>(req), r);
    });
  });
  http.Get(R"(/api/campaigns/([^/]+)/results)", [stub](const httplib::Request& req, httplib::Response& res) {
    Answer<v1::CampaignResults>(req, res, [&](grpc::ClientContext* c, v1::CampaignResults* r) {
      return stub->GetCampaignResults(c, WithCampaignId<v1::GetCampaignResultsRequest>(req), r);
    });
  });
  // A change needs the Authorization header (not a cookie): another site's page cannot make the
  // browser send it.
  http.Post(R"(/api/campaigns/([^/]+)/cancel)", [stub](const httplib::Request& req, httplib::Response& res) {
    Answer<v1::Campaign>(req, res, [&](grpc::ClientContext* c, v1::Campaign* r) {
      return stub->CancelCampaign(c, WithCampaignId<v1::CancelCampaignRequest>(req), r);
    });
  });
}

// The store's public SQL views (docs/sql.md) for the pages: the same rows a dashboard's SQL
// reads, so the views stay the contract. Reads go through one read-only connection.
class Views {
 public:
  explicit Views(std::unique_ptr<storage::Database> db) : db_(std::move(db)) {}

  // {"<key>": [row, ...]}: each row an object of the query's columns (numbers exact, NULL null).
  StatusOr<std::string> Rows(const std::string& key, const std::string& sql, const std::vector<std::string>& params) {
    std::lock_guard<std::mutex> lock(mutex_);
    StatusOr<storage::Statement> q = db_->Prepare(sql);
    if (!q.ok()) return q.status();
    for (size_t i = 0; i < params.size(); ++i) q->Bind(static_cast<int>(i + 1), params[i]);
    std::string out = "{" + JsonString(key) + ": [";
    std::vector<std::string> names;
    for (int i = 0; i < q->ColumnCount(); ++i) names.push_back(JsonString(q->ColumnName(i)) + ": ");
    for (bool first = true;; first = false) {
      StatusOr<bool> row = q->Step();
      if (!row.ok()) return row.status();
      if (!*row) break;
      out += first ? "{" : ", {";
      for (int i = 0; i < static_cast<int>(names.size()); ++i) {
        out += (i == 0 ? "" : ", ") + names[static_cast<size_t>(i)];
        if (q->ColumnIsNull(i)) {
          out += "null";
        } else if (q->ColumnIsNumber(i)) {
          char number[40];
          std::snprintf(number, sizeof number, "%.17g", q->ColumnDouble(i));
          out += number;
        } else {
          out += JsonString(q->ColumnText(i));
        }
      }
      out += "}";
    }
    return out + "]}";
  }

  // Whether `sql` (with `params`) gives a row.
  StatusOr<bool> Any(const std::string& sql, const std::vector<std::string>& params) {
    std::lock_guard<std::mutex> lock(mutex_);
    StatusOr<storage::Statement> q = db_->Prepare(sql);
    if (!q.ok()) return q.status();
    for (size_t i = 0; i < params.size(); ++i) q->Bind(static_cast<int>(i + 1), params[i]);
    return q->Step();
  }

 private:
  std::mutex mutex_;
  std::unique_ptr<storage::Database> db_;
};

// Whether the caller may look: the service's own answer to its token (a viewer may).
using Authorize = std::function<grpc::Status(grpc::ClientContext*)>;

// The service's verdict on the request's token; false (and the error answered) when refused.
bool Allowed(const httplib::Request& req, httplib::Response& res, const Authorize& authorize) {
  grpc::ClientContext context;
  ForRequest(req, &context);
  const grpc::Status s = authorize(&context);
  if (s.ok()) return true;
  Error(res, HttpStatusOf(s.error_code()), CodeName(s.error_code()), s.error_message());
  return false;
}

// A view's rows as the answer (the caller already allowed).
void ViewRows(httplib::Response& res, const StatusOr<std::string>& json) {
  if (!json.ok()) return Error(res, 503, "UNAVAILABLE", json.status().message());
  res.set_header("Cache-Control", "no-store");
  res.set_content(*json, "application/json");
}

// Answers from a view after the service has accepted the caller's token (any role may look).
void ViewAnswer(const httplib::Request& req, httplib::Response& res, const Authorize& authorize,
                const std::function<StatusOr<std::string>()>& query) {
  if (!Allowed(req, res, authorize)) return;
  ViewRows(res, query());
}

void ViewRoutes(httplib::Server& http, Authorize stub, std::shared_ptr<Views> views, HttpGateway::Kind kind) {
  // A campaign's figures (point_figures), in the order the pages draw them; an unknown campaign
  // is a 404 as its /results are.
  const std::string campaigns = kind == HttpGateway::Kind::kLab ? "lab_campaigns" : "campaigns";
  http.Get(R"(/api/campaigns/([^/]+)/figures)", [stub, views, campaigns](const httplib::Request& req,
                                                                         httplib::Response& res) {
    const std::string id = req.matches[1];
    if (!Allowed(req, res, stub)) return;
    const StatusOr<bool> known = views->Any("SELECT 1 FROM " + campaigns + " WHERE campaign_id = ?", {id});
    if (known.ok() && !*known) return Error(res, 404, "NOT_FOUND", "campaign " + QuoteForMessage(id) + " not found");
    ViewRows(res, views->Rows("figures",
                              "SELECT * FROM point_figures WHERE campaign_id = ? ORDER BY point_index, axis DESC, quantity",
                              {id}));
  });
  // The devices with finished campaigns (device_trends).
  http.Get("/api/devices", [stub, views](const httplib::Request& req, httplib::Response& res) {
    ViewAnswer(req, res, stub, [&] {
      return views->Rows("devices",
                         "SELECT device_serial, device, count(DISTINCT campaign_id) AS campaigns, "
                         "max(finished_unix_s) AS last_finished_unix_s FROM device_trends "
                         "GROUP BY device_serial, device ORDER BY device_serial, device",
                         {});
    });
  });
  // One device's figures over time (device_trends), optionally of one quantity.
  http.Get("/api/trends", [stub, views](const httplib::Request& req, httplib::Response& res) {
    const std::string serial = req.get_param_value("device_serial");
    const std::string quantity = req.get_param_value("quantity");
    if (serial.empty()) return Error(res, 400, "INVALID_ARGUMENT", "device_serial is required (/api/devices lists them)");
    if (!quantity.empty() && quantity != "sensitivity" && quantity != "phase" && quantity != "relative_drift" &&
        quantity != "tilt_offset") {
      return Error(res, 400, "INVALID_ARGUMENT",
                   "quantity: sensitivity, phase, relative_drift or tilt_offset, got '" + quantity + "'");
    }
    ViewAnswer(req, res, stub, [&] {
      return views->Rows("trends",
                         "SELECT * FROM device_trends WHERE device_serial = ? AND (? = '' OR quantity = ?) "
                         "ORDER BY finished_unix_s, campaign_id, point_index, axis DESC, quantity LIMIT 100000",
                         {serial, quantity, quantity});
    });
  });
}

void LabRoutes(httplib::Server& http, std::shared_ptr<v1::LabService::Stub> stub) {
  http.Get("/api/rigs", [stub](const httplib::Request& req, httplib::Response& res) {
    Answer<v1::ListRigsResponse>(req, res, [&](grpc::ClientContext* c, v1::ListRigsResponse* r) {
      return stub->ListRigs(c, v1::ListRigsRequest(), r);
    });
  });
  http.Get("/api/campaigns", [stub](const httplib::Request& req, httplib::Response& res) {
    Answer<v1::ListLabCampaignsResponse>(req, res, [&](grpc::ClientContext* c, v1::ListLabCampaignsResponse* r) {
      return stub->ListLabCampaigns(c, v1::ListLabCampaignsRequest(), r);
    });
  });
  http.Get(R"(/api/campaigns/([^/]+))", [stub](const httplib::Request& req, httplib::Response& res) {
    Answer<v1::LabCampaign>(req, res, [&](grpc::ClientContext* c, v1::LabCampaign* r) {
      return stub->GetLabCampaign(c, WithCampaignId<v1::GetLabCampaignRequest>(req), r);
    });
  });
  http.Get(R"(/api/campaigns/([^/]+)/results)", [stub](const httplib::Request& req, httplib::Response& res) {
    Answer<v1::LabCampaignResults>(req, res, [&](grpc::ClientContext* c, v1::LabCampaignResults* r) {
      return stub->GetLabCampaignResults(c, WithCampaignId<v1::GetLabCampaignResultsRequest>(req), r);
    });
  });
  http.Post(R"(/api/campaigns/([^/]+)/cancel)", [stub](const httplib::Request& req, httplib::Response& res) {
    Answer<v1::LabCampaign>(req, res, [&](grpc::ClientContext* c, v1::LabCampaign* r) {
      return stub->CancelLabCampaign(c, WithCampaignId<v1::CancelLabCampaignRequest>(req), r);
    });
  });
}

std::string LiveJson(const LiveSnapshot& l, double now_s) {
  std::string j = "{\"rig_id\": " + JsonString(l.rig_id) + ", \"campaign_id\": " + JsonString(l.campaign_id) +
                  ", \"point_index\": " + std::to_string(l.point_index);
  // Legs and tilt samples of another run than the pose's (the previous campaign's last, before
  // this run's first arrives) are null, not mixed in.
  const bool legs = l.legs_campaign_id == l.campaign_id && l.legs_point_index == l.point_index;
  const bool tilt = l.tilt_campaign_id == l.campaign_id && l.tilt_point_index == l.point_index;
  const auto number = [&](const char* key, double v, bool present = true) {
    char text[64];
    if (present) {
      std::snprintf(text, sizeof text, ", \"%s\": %.9g", key, std::isfinite(v) ? v : 0.0);
    } else {
      std::snprintf(text, sizeof text, ", \"%s\": null", key);
    }
    j += text;
  };
  const auto array = [&](const char* key, const double* v, int n, bool present = true) {
    if (!present) {
      j += std::string(", \"") + key + "\": null";
      return;
    }
    j += std::string(", \"") + key + "\": [";
    for (int i = 0; i < n; ++i) {
      char text[32];
      std::snprintf(text, sizeof text, "%s%.9g", i == 0 ? "" : ", ", std::isfinite(v[i]) ? v[i] : 0.0);
      j += text;
    }
    j += "]";
  };
  number("pose_t_s", l.pose_t_s);
  array("commanded_rpy_deg", l.commanded_rpy_deg, 3);
  array("actual_rpy_deg", l.actual_rpy_deg, 3);
  array("commanded_position_m", l.commanded_position_m, 3);
  array("actual_position_m", l.actual_position_m, 3);
  number("legs_t_s", l.legs_t_s, legs);
  array("legs_commanded_m", l.legs_commanded_m, 6, legs);
  array("legs_measured_m", l.legs_measured_m, 6, legs);
  number("tilt_t_s", l.tilt_t_s, tilt);
  number("tilt_roll_deg", l.tilt_roll_deg, tilt);
  number("tilt_pitch_deg", l.tilt_pitch_deg, tilt);
  number("true_roll_deg", l.true_roll_deg, tilt);
  number("true_pitch_deg", l.true_pitch_deg, tilt);
  number("pose_samples", static_cast<double>(l.pose_samples));
  number("legs_samples", static_cast<double>(l.legs_samples));
  number("tilt_samples", static_cast<double>(l.tilt_samples));
  number("age_s", now_s - l.received_s);
  return j + "}";
}

// /api/live: server-sent events of the rigs' latest state, decimated for the browser. Each
// stream holds one of the server's HTTP threads, so at most kMaxLive run at once.
void LiveRoute(httplib::Server& http, LiveFeed* feed, Authorize authorize, std::shared_ptr<std::atomic<bool>> stopping,
               const std::string& default_rig_id) {
  constexpr int kMaxLive = 4;
  auto streams = std::make_shared<std::atomic<int>>(0);
  http.Get("/api/live", [=](const httplib::Request& req, httplib::Response& res) {
    int max_hz = 10;
    if (req.has_param("max_hz")) {
      const std::string text = req.get_param_value("max_hz");
      char* tail = nullptr;
      const long v = std::strtol(text.c_str(), &tail, 10);
      if (text.empty() || *tail != '\0' || v < 1 || v > 20) {
        return Error(res, 400, "INVALID_ARGUMENT", "max_hz must be a whole number in [1, 20], got '" + text + "'");
      }
      max_hz = static_cast<int>(v);
    }
    if (!Allowed(req, res, authorize)) return;
    if (streams->fetch_add(1) >= kMaxLive) {
      streams->fetch_sub(1);
      return Error(res, 429, "RESOURCE_EXHAUSTED", "at most " + std::to_string(kMaxLive) + " live views at once");
    }
    const std::string rig_id = req.has_param("rig_id") ? req.get_param_value("rig_id") : default_rig_id;
    const double period_s = 1.0 / max_hz;
    res.set_header("Cache-Control", "no-store");
    res.set_header("X-Accel-Buffering", "no");
    auto seen = std::make_shared<uint64_t>(~uint64_t{0});
    auto last_sent = std::make_shared<double>(0.0);
    auto last_write = std::make_shared<double>(0.0);
    res.set_chunked_content_provider(
        "text/event-stream",
        [=](size_t, httplib::DataSink& sink) {
          // One event a period at most, when something new came in; a comment every 5 s keeps
          // an idle stream open (and finds a gone client). Every wait is short, so a stopping
          // server ends the stream within a quarter of a second.
          const auto clock = [] {
            return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
          };
          while (!stopping->load()) {
            const double wait = *last_sent + period_s - clock();
            if (wait > 0.0) {
              std::this_thread::sleep_for(std::chrono::duration<double>(std::min(wait, 0.25)));
              continue;
            }
            const uint64_t sequence = feed->WaitNewer(*seen, 0.25);
            const double at = clock();
            std::string event;
            if (sequence != *seen) {
              *seen = sequence;
              std::string rigs;
              for (const auto& [id, snapshot] : feed->Latest(rig_id)) {
                rigs += (rigs.empty() ? "" : ", ") + LiveJson(snapshot, at);
              }
              event = "data: {\"rigs\": [" + rigs + "]}\n\n";
              *last_sent = at;
            } else if (at - *last_write >= 5.0) {
              event = ": idle\n\n";
            } else {
              continue;
            }
            *last_write = at;
            return sink.write(event.data(), event.size());
          }
          sink.done();
          return true;
        },
        [streams](bool) { streams->fetch_sub(1); });
  });
}

}  // namespace

StatusOr<std::unique_ptr<HttpGateway>> HttpGateway::Start(const std::string& listen,
                                                          std::shared_ptr<grpc::Channel> channel,
                                                          const Options& options) {
  const Kind kind = options.kind;
  const std::string& db_path = options.db_path;
  const size_t colon = listen.rfind(':');
  if (colon == std::string::npos || colon == 0) return InvalidArgument("http: HOST:PORT, got " + listen);
  const v1::TlsConfig* tls = options.tls != nullptr && !options.tls->cert_file().empty() ? options.tls : nullptr;
  if (tls == nullptr && !IsLoopbackListen(listen)) {
    return InvalidArgument("http " + listen + " is not a loopback address: without TLS the dashboard serves "
                           "plain HTTP on loopback only");
  }
  std::string host = listen.substr(0, colon);
  if (host.size() > 2 && host.front() == '[' && host.back() == ']') host = host.substr(1, host.size() - 2);
  char* end = nullptr;
  const long port = std::strtol(listen.c_str() + colon + 1, &end, 10);
  if (*end != '\0' || port < 0 || port > 65535) return InvalidArgument("http: bad port in " + listen);

  std::unique_ptr<HttpGateway> g(new HttpGateway());
  if (tls != nullptr) {
    // HTTPS with the gRPC server's own certificate; with a client CA, mutual TLS as for gRPC.
    auto https = std::make_unique<httplib::SSLServer>(
        tls->cert_file().c_str(), tls->key_file().c_str(),
        tls->client_ca_file().empty() ? nullptr : tls->client_ca_file().c_str());
    if (!https->is_valid()) {
      return InvalidArgument("http: the TLS certificate " + tls->cert_file() + " or its key " + tls->key_file() +
                             (tls->client_ca_file().empty() ? "" : " or the client CA " + tls->client_ca_file()) +
                             " does not load");
    }
    g->http_ = std::move(https);
  } else {
    g->http_ = std::make_unique<httplib::Server>();
  }
  g->https_ = tls != nullptr;
  httplib::Server& http = *g->http_;

  for (const char* page : {"/", "/campaigns", "/compare", "/trend", "/live"}) {
    http.Get(page, [](const httplib::Request&, httplib::Response& res) { Serve(res, "page.html"); });
  }
  http.Get(R"(/campaigns/([^/]+))", [](const httplib::Request&, httplib::Response& res) { Serve(res, "page.html"); });
  // No icon: an empty answer, not a 404 in every browser's console.
  http.Get("/favicon.ico", [](const httplib::Request&, httplib::Response& res) { res.status = 204; });
  http.Get(R"(/static/([A-Za-z0-9_.-]+))", [](const httplib::Request& req, httplib::Response& res) {
    Serve(res, req.matches[1]);
  });
  const std::string kind_json = kind == Kind::kLab ? "{\"kind\": \"lab\"}" : "{\"kind\": \"rig\"}";
  http.Get("/api/server", [kind_json](const httplib::Request&, httplib::Response& res) {
    res.set_content(kind_json, "application/json");
  });
  // Who may look: a viewer, as the service itself says (WhoAmI of a rig, ListRigs of a lab).
  Authorize authorize;
  if (kind == Kind::kLab) {
    std::shared_ptr<v1::LabService::Stub> stub = v1::LabService::NewStub(channel);
    LabRoutes(http, stub);
    authorize = [stub](grpc::ClientContext* c) {
      v1::ListRigsResponse ignored;
      return stub->ListRigs(c, v1::ListRigsRequest(), &ignored);
    };
  } else {
    std::shared_ptr<v1::RigService::Stub> stub = v1::RigService::NewStub(channel);
    RigRoutes(http, stub);
    authorize = [stub](grpc::ClientContext* c) {
      v1::WhoAmIResponse ignored;
      return stub->WhoAmI(c, v1::WhoAmIRequest(), &ignored);
    };
  }
  if (options.live != nullptr) LiveRoute(http, options.live, authorize, g->stopping_, options.live_rig_id);
  if (!db_path.empty()) {
    StatusOr<std::unique_ptr<storage::Database>> db = storage::Database::OpenReadOnly(db_path);
    if (!db.ok()) return db.status();
    ViewRoutes(http, authorize, std::make_shared<Views>(*std::move(db)), kind);
  }
  http.set_error_handler([](const httplib::Request& req, httplib::Response& res) {
    if (!res.body.empty()) return;
    if (res.status == 404) return Error(res, 404, "NOT_FOUND", "no route " + req.method + " " + req.path);
    Error(res, res.status, "BAD_REQUEST", "HTTP " + std::to_string(res.status) + " for " + req.method + " " + req.path +
                                              (req.method == "POST" ? " (a POST needs a Content-Length, 0 for none)" : ""));
  });
  // Debian's cpp-httplib compresses with brotli at its highest quality when a browser accepts it:
  // 3 s for a 40-point campaign's 0.8 MB of results. gzip (milliseconds) is offered instead.
  http.set_pre_routing_handler([](const httplib::Request& req, httplib::Response&) {
    auto& headers = const_cast<httplib::Request&>(req).headers;
    const auto it = headers.find("Accept-Encoding");
    if (it != headers.end()) {
      const bool gzip = it->second.find("gzip") != std::string::npos;
      headers.erase(it);
      if (gzip) headers.emplace("Accept-Encoding", "gzip");
    }
    return httplib::Server::HandlerResponse::Unhandled;
  });
  http.set_payload_max_length(1 << 16);
  http.set_read_timeout(10, 0);
  http.set_write_timeout(10, 0);

  g->port_ = port == 0 ? http.bind_to_any_port(host) : (http.bind_to_port(host, static_cast<int>(port)) ? static_cast<int>(port) : -1);
  if (g->port_ <= 0) return Unavailable("http: cannot listen on " + listen);
  g->thread_ = std::thread([raw = g->http_.get()] { raw->listen_after_bind(); });
  return g;
}

std::string HttpGateway::ListeningLine(const std::string& listen) const {
  return std::string(https_ ? "https" : "http") + " listening on " + listen.substr(0, listen.rfind(':')) + ":" +
         std::to_string(port_);
}

HttpGateway::~HttpGateway() {
  stopping_->store(true);  // live streams end within a quarter of a second
  if (http_) http_->stop();
  if (thread_.joinable()) thread_.join();
}

}  // namespace conelab::server
