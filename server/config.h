// The rig server's configuration (conelab.v1.RigConfig): defaults and validation, separate from
// main() so that tests and the fuzzer exercise exactly what the server runs with.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "conelab/v1/config.pb.h"
#include "core/common/status.h"

namespace conelab::server {

// The addresses a host name or literal resolves to ("127.0.0.1", "::1", ...); empty when it does
// not resolve. The system's resolver by default; tests and the fuzzer pass their own (no DNS).
using HostResolver = std::function<std::vector<std::string>(const std::string& host)>;
std::vector<std::string> SystemResolve(const std::string& host);
// Literals only (never a name lookup).
std::vector<std::string> NumericResolve(const std::string& host);

// Fills the defaults into `config` and checks every field: INVALID_ARGUMENT naming the field and
// its allowed range. Transport: TLS needs cert_file, key_file and tokens; plaintext needs a
// loopback listen address (every address its host resolves to); exactly one of them. Does not
// read any file. `host_name` makes the default rig id.
Status ResolveConfig(v1::RigConfig* config, const std::string& host_name,
                     const HostResolver& resolve = SystemResolve);

// The pieces of ResolveConfig a lab server's configuration shares (lab/lab_config.h):
// "HOST:PORT" with a port 0 to 65535; the limits' defaults and ranges; the transport (TLS with
// tokens, or plaintext on a loopback `listen` only).
Status CheckListen(const std::string& listen);
Status ResolveLimits(v1::ServerLimits* limits);
Status ResolveTransport(const std::string& listen, const v1::TlsConfig& tls, bool plaintext,
                        const google::protobuf::RepeatedPtrField<v1::TokenEntry>& tokens,
                        const HostResolver& resolve = SystemResolve);

// The dashboard's address (http_listen): HTTPS with the server's own TLS (tls.cert_file and
// tls.key_file, not plaintext) on any address, plain HTTP on a loopback address only.
Status CheckHttpListen(const std::string& listen, const v1::TlsConfig& tls, bool plaintext,
                       const HostResolver& resolve = SystemResolve);

// True when every address the host of `listen` ("HOST:PORT", "[::1]:0") resolves to is a
// loopback address (127.0.0.0/8, ::1); false when it resolves to none.
bool IsLoopbackListen(const std::string& listen, const HostResolver& resolve = SystemResolve);

}  // namespace conelab::server
