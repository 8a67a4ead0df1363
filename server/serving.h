// What conelab-rigd and conelab-labd serve with: the transport from the config (TLS, optionally
// mutual, or plaintext) and a gRPC server with health, reflection and keepalive.
#pragma once

#include <signal.h>

#include <memory>
#include <string>
#include <vector>

#include <grpcpp/grpcpp.h>

#include "conelab/v1/config.pb.h"
#include "core/common/status.h"

namespace conelab::server {

// A PEM file's text; INVALID_ARGUMENT naming `field` when it cannot be read or is not PEM.
StatusOr<std::string> ReadPem(const std::string& path, const std::string& field);

// The server's transport: plaintext, or TLS from `tls` (client certificates required when
// tls.client_ca_file is set). Reads the files.
StatusOr<std::shared_ptr<grpc::ServerCredentials>> ServerCredentials(bool plaintext,
                                                                     const v1::TlsConfig& tls);

// A server listening on `listen` with `services`, gRPC health and reflection (`port`: the one
// bound, 0 when it could not listen). Keepalive from `limits`.
std::unique_ptr<grpc::Server> BuildServer(const std::string& listen, const v1::ServerLimits& limits,
                                          const std::shared_ptr<grpc::ServerCredentials>& credentials,
                                          const std::vector<grpc::Service*>& services, int* port);

// One server per database: an exclusive flock on DB_PATH-lock, held for the process's life (the
// kernel drops it with the process, kill -9 included). FAILED_PRECONDITION naming `program` when
// another holds it.
Status LockDatabase(const std::string& db_path, const std::string& program);

// SIGTERM and SIGINT blocked in the calling thread and every thread it starts from then on, to be
// taken by sigwait on the returned set. Call it first in main(), before anything (gRPC, DDS,
// the log) may start a thread: a thread with them unblocked would take the signal and die by
// it — no clean stop, no ramp home.
sigset_t BlockStopSignals();

// "listening on HOST:PORT" on stdout, flushed: what scripts wait for.
void PrintListening(const std::string& listen, int port);

}  // namespace conelab::server
