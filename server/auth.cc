#include "server/auth.h"

#include "core/common/format.h"

#include <set>

#include "server/token.h"

namespace conelab::server {

Status ValidateTokens(const google::protobuf::RepeatedPtrField<v1::TokenEntry>& tokens) {
  std::set<std::string> names, hashes;
  for (int i = 0; i < tokens.size(); ++i) {
    const v1::TokenEntry& t = tokens[i];
    const std::string where = "tokens[" + std::to_string(i) + "]";
    if (t.name().empty()) return InvalidArgument(where + ".name is required");
    // A name is a submitter's identity in the store and in messages: short and printable.
    bool printable = t.name().size() <= 64;
    for (const char c : t.name()) printable = printable && c > 0x20 && c < 0x7f;
    if (!printable) {
      return InvalidArgument(where + ".name must be 1 to 64 printable ASCII characters without "
                             "spaces, got " + QuoteForMessage(t.name()));
    }
    if (!names.insert(t.name()).second) {
      return InvalidArgument(where + ".name '" + t.name() + "' is used twice");
    }
    if (t.role() != v1::ROLE_VIEWER && t.role() != v1::ROLE_OPERATOR && t.role() != v1::ROLE_ADMIN) {
      return InvalidArgument(where + ".role must be ROLE_VIEWER, ROLE_OPERATOR or ROLE_ADMIN");
    }
    const std::string& h = t.sha256_hex();
    bool hex = h.size() == 64;
    for (const char c : h) hex = hex && ((c >= '0' && c <= '9') || (c >= 'a' && c <= 'f'));
    if (!hex) {
      return InvalidArgument(where + ".sha256_hex must be 64 lower-case hex digits (conelab token new)");
    }
    // One token, one identity: the same token twice would give whichever role came last.
    if (!hashes.insert(h).second) {
      return InvalidArgument(where + ".sha256_hex is the same token as an earlier entry's");
    }
  }
  return Status::Ok();
}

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
  const std::string hash = Sha256Hex(value.substr(kBearer.size()));
  const v1::TokenEntry* match = nullptr;
  for (const v1::TokenEntry& t : tokens_) {  // every entry is compared: no early exit
    if (ConstantTimeEqual(hash, t.sha256_hex())) match = &t;
  }
  if (match == nullptr) return Unauthenticated("unknown or revoked token");
  if (match->role() < needed) {
    return PermissionDenied(std::string(call) + " needs the " + std::string(RoleName(needed)) +
                            " role; '" + match->name() + "' is " +
                            std::string(RoleName(match->role())));
  }
  return Caller{match->name(), match->role()};
}

}  // namespace conelab::server
