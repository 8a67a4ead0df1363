// libFuzzer: the rig server's config file (JSON of conelab.v1.RigConfig) through the parser and
// the server's own defaults and validation (tokens, transport, limits).
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "conelab/v1/config.pb.h"
#include "proto/convert/json_message.h"
#include "server/config.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view json(reinterpret_cast<const char*>(data), size);
  conelab::v1::RigConfig config;
  if (!conelab::ParseJsonMessage(json, "config", &config).ok()) return 0;
  // Literal addresses only: a fuzzed host name must never become a DNS query.
  (void)conelab::server::ResolveConfig(&config, "fuzz", conelab::server::NumericResolve);
  return 0;
}
