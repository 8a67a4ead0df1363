// Authentication and authorization of RigService calls: the bearer token in the call's
// "authorization" metadata is hashed and looked up among the configured TokenEntry hashes; the
// entry's role must reach the call's role. Tokens never appear in messages or logs.
#pragma once

#include <string>
#include <vector>

#include <grpcpp/server_context.h>

#include "conelab/v1/config.pb.h"
#include "core/common/status.h"

namespace conelab::server {

struct Caller {
  std::string name;
  v1::Role role = v1::ROLE_UNSPECIFIED;
};

class Authorizer {
 public:
  // No tokens: development mode, every caller is the admin "anonymous" (the server allows it on
  // plaintext loopback only).
  explicit Authorizer(std::vector<v1::TokenEntry> tokens) : tokens_(std::move(tokens)) {}

  bool enabled() const { return !tokens_.empty(); }

  // The caller of `context` if its role reaches `needed`; UNAUTHENTICATED without a known token,
  // PERMISSION_DENIED naming the call and the role it needs.
  StatusOr<Caller> Check(const grpc::ServerContext& context, v1::Role needed,
                         std::string_view call) const;

 private:
  std::vector<v1::TokenEntry> tokens_;
};

}  // namespace conelab::server
