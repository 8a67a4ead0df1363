// Bearer tokens of a conelab server: generation, the stored form (SHA-256, hex) and roles —
// what the server checks and what `conelab token new` makes (conelab::auth, no gRPC).
// Tokens are 256-bit random strings ("clb_" + 64 hex digits); being high-entropy they need no
// slow password hash, and the server keeps only their SHA-256 (a leaked config grants nothing).
#pragma once

#include <optional>
#include <string>
#include <string_view>

#include "conelab/v1/config.pb.h"
#include "core/common/status.h"

namespace conelab::auth {

// Lower-case hex SHA-256 of `text`.
std::string Sha256Hex(std::string_view text);

// A new random token from the operating system's CSPRNG.
StatusOr<std::string> NewToken();

// "viewer" | "operator" | "admin" <-> Role.
std::string_view RoleName(v1::Role role);
std::optional<v1::Role> ParseRole(std::string_view name);

// Checks a config's token list: names short, printable, unique; roles set; 64-digit hex
// hashes, each token listed once. INVALID_ARGUMENT naming the entry ("tokens[1].name ...").
Status ValidateTokens(const google::protobuf::RepeatedPtrField<v1::TokenEntry>& tokens);

// Byte strings compared in time independent of where they differ.
bool ConstantTimeEqual(std::string_view a, std::string_view b);

}  // namespace conelab::auth
