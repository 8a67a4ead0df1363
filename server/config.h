// The rig server's configuration (conelab.v1.RigConfig): defaults and validation, separate from
// main() so that tests and the fuzzer exercise exactly what the server runs with.
#pragma once

#include <string>

#include "conelab/v1/config.pb.h"
#include "core/common/status.h"

namespace conelab::server {

// Fills the defaults into `config` and checks every field: INVALID_ARGUMENT naming the field and
// its allowed range. Transport: TLS needs cert_file, key_file and tokens; plaintext needs a
// loopback listen address; exactly one of them. Does not read any file. `host_name` makes the
// default rig id.
Status ResolveConfig(v1::RigConfig* config, const std::string& host_name);

// 127.0.0.0/8, ::1 or localhost, with a port: "127.0.0.1:50051", "[::1]:0".
bool IsLoopbackListen(const std::string& listen);

}  // namespace conelab::server
