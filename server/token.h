// Bearer tokens of the rig server: generation, the stored form (SHA-256, hex) and roles.
// Tokens are 256-bit random strings ("clb_" + 64 hex digits); being high-entropy they need no
// slow password hash, and the server keeps only their SHA-256 (a leaked config grants nothing).
#pragma once

#include <optional>
#include <string>
#include <string_view>

#include "conelab/v1/config.pb.h"
#include "core/common/status.h"

namespace conelab::server {

// Lower-case hex SHA-256 of `text`.
std::string Sha256Hex(std::string_view text);

// A new random token from the operating system's CSPRNG.
StatusOr<std::string> NewToken();

// "viewer" | "operator" | "admin" <-> Role.
std::string_view RoleName(v1::Role role);
std::optional<v1::Role> ParseRole(std::string_view name);

// Byte strings compared in time independent of where they differ.
bool ConstantTimeEqual(std::string_view a, std::string_view b);

}  // namespace conelab::server
