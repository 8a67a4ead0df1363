#include "server/config.h"

#include <arpa/inet.h>
#include <netdb.h>
#include <netinet/in.h>
#include <sys/socket.h>

#include <algorithm>
#include <cctype>
#include <cmath>

#include "core/common/format.h"
#include "auth/token.h"

namespace conelab::server {
namespace {

Status IntInRange(const std::string& field, int64_t value, int64_t lo, int64_t hi) {
  if (value < lo || value > hi) {
    return InvalidArgument(field + " must be in [" + std::to_string(lo) + ", " +
                           std::to_string(hi) + "], got " + std::to_string(value));
  }
  return Status::Ok();
}

// value in (lo, hi] (lo_open) or [lo, hi]; NaN and infinities are out of range.
Status DoubleInRange(const std::string& field, double value, double lo, bool lo_open, double hi) {
  const bool ok = std::isfinite(value) && (lo_open ? value > lo : value >= lo) && value <= hi;
  if (ok) return Status::Ok();
  return InvalidArgument(field + " must be in " + (lo_open ? "(" : "[") + FormatNumber(lo) + ", " +
                         FormatNumber(hi) + "], got " + FormatNumber(value));
}

template <typename Setter>
void Default(int32_t value, int32_t fallback, Setter set) {
  if (value == 0) set(fallback);
}

}  // namespace

namespace {

std::vector<std::string> Resolve(const std::string& host) {
  addrinfo hints{};
  hints.ai_family = AF_UNSPEC;
  hints.ai_socktype = SOCK_STREAM;
  addrinfo* found = nullptr;
  std::vector<std::string> out;
  if (getaddrinfo(host.c_str(), nullptr, &hints, &found) != 0) return out;
  for (const addrinfo* a = found; a != nullptr; a = a->ai_next) {
    char text[INET6_ADDRSTRLEN] = "";
    if (getnameinfo(a->ai_addr, a->ai_addrlen, text, sizeof text, nullptr, 0, NI_NUMERICHOST) == 0) {
      out.push_back(text);
    }
  }
  freeaddrinfo(found);
  return out;
}

bool IsLoopbackAddress(const std::string& address) {
  in_addr v4{};
  if (inet_pton(AF_INET, address.c_str(), &v4) == 1) return (ntohl(v4.s_addr) >> 24) == 127;
  in6_addr v6{};
  if (inet_pton(AF_INET6, address.c_str(), &v6) == 1) return IN6_IS_ADDR_LOOPBACK(&v6) != 0;
  return false;
}

}  // namespace

std::vector<std::string> SystemResolve(const std::string& host) { return Resolve(host); }
std::vector<std::string> NumericResolve(const std::string& host) {
  // inet_pton, not getaddrinfo: no name service, no files read (the config fuzzer calls it).
  in_addr v4{};
  in6_addr v6{};
  if (inet_pton(AF_INET, host.c_str(), &v4) == 1 || inet_pton(AF_INET6, host.c_str(), &v6) == 1) {
    return {host};
  }
  return {};
}

Status CheckHttpListen(const std::string& listen, const v1::TlsConfig& tls, bool plaintext,
                       const HostResolver& resolve) {
  const Status address = CheckListen(listen);
  if (!address.ok()) return InvalidArgument("http_listen: " + address.message());
  const bool https = !plaintext && !tls.cert_file().empty() && !tls.key_file().empty();
  if (!https && !IsLoopbackListen(listen, resolve)) {
    return InvalidArgument("http_listen " + listen + " is not a loopback address: without TLS the dashboard "
                           "serves plain HTTP on loopback only (with tls.cert_file and tls.key_file it "
                           "serves HTTPS on any address)");
  }
  return Status::Ok();
}

bool IsLoopbackListen(const std::string& listen, const HostResolver& resolve) {
  const size_t colon = listen.rfind(':');
  if (colon == std::string::npos) return false;
  std::string host = listen.substr(0, colon);
  if (host.size() >= 2 && host.front() == '[' && host.back() == ']') {
    host = host.substr(1, host.size() - 2);
  }
  if (host.empty()) return false;  // ":PORT" listens on every interface
  // Resolve, then check every address the server would listen on: a name is only as loopback as
  // what it resolves to (an /etc/hosts entry can send any name anywhere).
  const std::vector<std::string> addresses = resolve(host);
  if (addresses.empty()) return false;
  return std::all_of(addresses.begin(), addresses.end(), IsLoopbackAddress);
}

namespace {

// The rig id (defaulted from the host name) and the listen address.
Status ResolveIdentity(v1::RigConfig* c, const std::string& host_name) {
  if (c->rig_id().empty()) c->set_rig_id("rig-" + (host_name.empty() ? "localhost" : host_name));
  if (c->rig_id().size() > 63) return InvalidArgument("rig_id is at most 63 characters");
  // It names the rig on DDS, in the store and in file names: letters, digits, '-', '_', '.'.
  for (const char ch : c->rig_id()) {
    if (!std::isalnum(static_cast<unsigned char>(ch)) && ch != '-' && ch != '_' && ch != '.') {
      return InvalidArgument("rig_id may hold letters, digits, '-', '_' and '.' only, got " +
                             QuoteForMessage(c->rig_id()));
    }
  }
  if (c->listen().empty()) c->set_listen("127.0.0.1:50051");
  return CheckListen(c->listen());
}

// The server's own settings: database, DDS domain, pacing, servo rate, traces, backend, priority.
Status ResolveRunSettings(v1::RigConfig* c) {
  if (c->db_path().empty()) c->set_db_path("conelab.db");
  CONELAB_RETURN_IF_ERROR(IntInRange("dds_domain", c->dds_domain(), 0, 232));
  if (!v1::Pacing_IsValid(c->pacing())) return InvalidArgument("pacing: unknown value");
  if (c->pacing() == v1::PACING_UNSPECIFIED) c->set_pacing(v1::PACING_REALTIME);
  if (c->servo_rate_hz() == 0) c->set_servo_rate_hz(1000.0);
  const double rate = c->servo_rate_hz();
  // The drives' current loop runs at 8 kHz: the servo rate divides it.
  if (!(rate >= 100.0 && rate <= 8000.0) || std::abs(8000.0 / rate - std::round(8000.0 / rate)) > 1e-9) {
    return InvalidArgument("servo_rate_hz must divide 8000 and be in [100, 8000] Hz");
  }
  if (c->trace_decimation() == 0) c->set_trace_decimation(10);
  CONELAB_RETURN_IF_ERROR(IntInRange("trace_decimation", c->trace_decimation(), 1, 1000));

  if (c->device_serial().empty()) c->set_device_serial("twin-" + c->rig_id());
  if (c->device_serial().size() > 64 ||
      c->device_serial().find_first_not_of("ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789-_.") !=
          std::string::npos) {
    return InvalidArgument("device_serial: up to 64 letters, digits, '-', '_' or '.', got " +
                           QuoteForMessage(c->device_serial()));
  }
  if (c->traceability().size() > 4096) {
    return InvalidArgument("traceability: at most 4096 bytes (a statement with certificate numbers), got " +
                           std::to_string(c->traceability().size()));
  }
  if (!c->http_listen().empty()) {
    CONELAB_RETURN_IF_ERROR(CheckHttpListen(c->http_listen(), c->tls(), c->plaintext()));
  }
  if (c->no_turntable() && c->no_hexapod()) {
    return InvalidArgument("no_turntable and no_hexapod: a rig needs one stage at least");
  }
  if (c->backend().empty()) c->set_backend("twin");
  if (c->backend() != "twin") {
    return InvalidArgument("backend: unknown rig backend " + QuoteForMessage(c->backend()) +
                           " (backends: twin)");
  }
  if (c->realtime_priority() == 0) c->set_realtime_priority(40);
  if (c->realtime_priority() != -1) {
    CONELAB_RETURN_IF_ERROR(IntInRange("realtime_priority", c->realtime_priority(), 1, 99));
  }
  return Status::Ok();
}

}  // namespace

Status CheckListen(const std::string& listen) {
  const size_t colon = listen.rfind(':');
  if (colon == std::string::npos || colon + 1 == listen.size()) {
    return InvalidArgument("listen must be HOST:PORT, got " + QuoteForMessage(listen));
  }
  // The port: digits, 0 (pick a free one) to 65535 — gRPC would take 70000 modulo 65536.
  const std::string port = listen.substr(colon + 1);
  bool digits = port.size() <= 5;
  for (const char ch : port) digits = digits && ch >= '0' && ch <= '9';
  if (!digits || std::stol(port) > 65535) {
    return InvalidArgument("listen: the port must be 0 to 65535, got " + QuoteForMessage(port));
  }
  return Status::Ok();
}

Status ResolveLimits(v1::ServerLimits* l) {
  Default(l->max_queued_per_submitter(), 20, [&](int v) { l->set_max_queued_per_submitter(v); });
  Default(l->max_watch_streams(), 64, [&](int v) { l->set_max_watch_streams(v); });
  Default(l->max_watch_backlog(), 1000, [&](int v) { l->set_max_watch_backlog(v); });
  Default(l->keepalive_time_s(), 30, [&](int v) { l->set_keepalive_time_s(v); });
  Default(l->keepalive_timeout_s(), 10, [&](int v) { l->set_keepalive_timeout_s(v); });
  CONELAB_RETURN_IF_ERROR(IntInRange("limits.max_queued_per_submitter", l->max_queued_per_submitter(), 1, 100000));
  CONELAB_RETURN_IF_ERROR(IntInRange("limits.max_watch_streams", l->max_watch_streams(), 1, 10000));
  CONELAB_RETURN_IF_ERROR(IntInRange("limits.max_watch_backlog", l->max_watch_backlog(), 10, 1000000));
  CONELAB_RETURN_IF_ERROR(IntInRange("limits.keepalive_time_s", l->keepalive_time_s(), 1, 86400));
  CONELAB_RETURN_IF_ERROR(IntInRange("limits.keepalive_timeout_s", l->keepalive_timeout_s(), 1, 3600));

  Default(l->max_watch_streams_per_caller(), std::min(16, l->max_watch_streams()),
          [&](int v) { l->set_max_watch_streams_per_caller(v); });
  Default(l->watch_write_timeout_s(), 10, [&](int v) { l->set_watch_write_timeout_s(v); });
  Default(l->max_page_bytes(), 1 << 20, [&](int v) { l->set_max_page_bytes(v); });
  CONELAB_RETURN_IF_ERROR(IntInRange("limits.max_watch_streams_per_caller", l->max_watch_streams_per_caller(), 1, l->max_watch_streams()));
  CONELAB_RETURN_IF_ERROR(IntInRange("limits.watch_write_timeout_s", l->watch_write_timeout_s(), 1, 3600));
  CONELAB_RETURN_IF_ERROR(IntInRange("limits.max_page_bytes", l->max_page_bytes(), 65536, 64 << 20));
  return Status::Ok();
}

namespace {

// The safety bounds a campaign may only tighten.
Status ResolveSafety(v1::SafetyLimits* safety) {
  auto default_double = [](double value, double fallback) { return value == 0.0 ? fallback : value; };
  safety->set_max_tracking_error_m(default_double(safety->max_tracking_error_m(), 0.03));
  safety->set_max_point_duration_s(default_double(safety->max_point_duration_s(), 3600.0));
  safety->set_max_campaign_motion_s(default_double(safety->max_campaign_motion_s(), 172800.0));
  if (!safety->has_stroke_margin_m()) safety->set_stroke_margin_m(0.002);
  CONELAB_RETURN_IF_ERROR(DoubleInRange("safety.max_tracking_error_m", safety->max_tracking_error_m(), 0.0, true, 0.1));
  CONELAB_RETURN_IF_ERROR(DoubleInRange("safety.stroke_margin_m", safety->stroke_margin_m(), 0.0, false, 0.01));
  CONELAB_RETURN_IF_ERROR(DoubleInRange("safety.max_point_duration_s", safety->max_point_duration_s(), 0.0, true, 86400.0));
  CONELAB_RETURN_IF_ERROR(DoubleInRange("safety.max_campaign_motion_s", safety->max_campaign_motion_s(), 0.0, true, 2592000.0));
  return Status::Ok();
}

}  // namespace

Status ResolveTransport(const std::string& listen, const v1::TlsConfig& tls, bool plaintext,
                        const google::protobuf::RepeatedPtrField<v1::TokenEntry>& tokens,
                        const HostResolver& resolve) {
  CONELAB_RETURN_IF_ERROR(auth::ValidateTokens(tokens));
  const bool want_tls = !tls.cert_file().empty() || !tls.key_file().empty() ||
                        !tls.client_ca_file().empty();
  if (want_tls && plaintext) return InvalidArgument("give either tls or plaintext, not both");
  if (!want_tls) {
    if (!plaintext) {
      return InvalidArgument(
          "no transport security configured: set tls.cert_file and tls.key_file (--tls-cert, "
          "--tls-key), or plaintext: true (--plaintext) on a loopback address");
    }
    if (!IsLoopbackListen(listen, resolve)) {
      return InvalidArgument("plaintext is allowed on a loopback listen address only (127.0.0.1, "
                             "::1, or a name resolving only to them), not " +
                             QuoteForMessage(listen) + "; configure tls");
    }
    return Status::Ok();
  }
  if (tls.cert_file().empty() || tls.key_file().empty()) {
    return InvalidArgument("tls needs both cert_file and key_file");
  }
  if (tokens.empty()) {
    return InvalidArgument("tls needs bearer tokens (config `tokens`; conelab token new)");
  }
  return Status::Ok();
}

Status ResolveConfig(v1::RigConfig* c, const std::string& host_name, const HostResolver& resolve) {
  CONELAB_RETURN_IF_ERROR(ResolveIdentity(c, host_name));
  CONELAB_RETURN_IF_ERROR(ResolveRunSettings(c));
  CONELAB_RETURN_IF_ERROR(ResolveLimits(c->mutable_limits()));
  CONELAB_RETURN_IF_ERROR(ResolveSafety(c->mutable_safety()));
  return ResolveTransport(c->listen(), c->tls(), c->plaintext(), c->tokens(), resolve);
}

}  // namespace conelab::server
