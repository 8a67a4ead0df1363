// The log of conelab-rigd and conelab-labd: levels, one line per event an operator acts on
// (start-up configuration, campaign and point transitions, refused calls with their code), and
// gRPC's own messages in the same stream instead of its raw "E1215 chttp2…" lines.
//
// Under systemd (stderr is the journal: $JOURNAL_STREAM names it) lines go to journald with
// their priority and the program as SYSLOG_IDENTIFIER; elsewhere to stderr as
//   2026-12-23T15:40:02.125Z conelab-rigd info campaign c-1a2b… started: 11 runs
// Never log a token: callers name principals, not credentials.
//
// Readiness: NotifyReady() tells systemd (Type=notify, $NOTIFY_SOCKET) the server serves;
// NotifyStopping() that it is going down. Both do nothing outside systemd.
//
// Thread-safe (spdlog's multi-threaded sinks).
#pragma once

#include <memory>
#include <string>
#include <string_view>

#include <grpcpp/support/server_interceptor.h>
#include <spdlog/spdlog.h>

#include "core/common/status.h"

namespace conelab::server {

// The levels --log-level takes, in increasing severity.
inline constexpr std::string_view kLogLevels = "debug, info, warn, error, off";

// Sets up the process's log for `program` at `level` (one of kLogLevels) and routes gRPC's log
// into it. INVALID_ARGUMENT naming --log-level for an unknown level.
Status InitServiceLog(std::string_view program, std::string_view level);

// sd_notify(READY=1 and STATUS=`status`) / (STOPPING=1). No-ops without $NOTIFY_SOCKET.
void NotifyReady(std::string_view status);
void NotifyStopping();

// A gRPC interceptor that logs every call answered with a status other than OK: the method, the
// code's name, the message and the peer. Expected outcomes of long calls (a watch the client
// cancelled) are logged at debug.
std::unique_ptr<grpc::experimental::ServerInterceptorFactoryInterface> RefusalLogInterceptor();

}  // namespace conelab::server
