#include "server/auth.h"

#include "core/common/format.h"

#include <set>

#include "auth/token.h"

namespace conelab::server {

StatusOr<Caller> Authorizer::Check(const grpc::ServerContext& context, v1::Role needed,
                                   std::string_view call) const {
  if (tokens_.empty()) return Caller{"anonymous", v1::ROLE_ADMIN};
  const auto& metadata = context.client_metadata();
  const auto found = metadata.find("authorization");
  if (found == metadata.end()) {
    return Unauthenticated("no bearer token: send metadata 'authorization: Bearer TOKEN'");
  }
  const std::string_view value(found->second.data(), found->second.size());
  constexpr std::string_view kBearer = "Bearer ";
  if (value.substr(0, kBearer.size()) != kBearer) {
    return Unauthenticated("the authorization metadata must be 'Bearer TOKEN'");
  }
  const std::string hash = auth::Sha256Hex(value.substr(kBearer.size()));
  const v1::TokenEntry* match = nullptr;
  for (const v1::TokenEntry& t : tokens_) {  // every entry is compared: no early exit
    if (auth::ConstantTimeEqual(hash, t.sha256_hex())) match = &t;
  }
  if (match == nullptr) return Unauthenticated("unknown or revoked token");
  if (match->role() < needed) {
    return PermissionDenied(std::string(call) + " needs the " + std::string(auth::RoleName(needed)) +
                            " role; '" + match->name() + "' is " +
                            std::string(auth::RoleName(match->role())));
  }
  return Caller{match->name(), match->role()};
}

}  // namespace conelab::server
