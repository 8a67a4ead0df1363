#include "auth/token.h"

#include "core/common/format.h"

#include <openssl/crypto.h>
#include <openssl/evp.h>
#include <openssl/rand.h>

#include <array>
#include <set>

namespace conelab::auth {
namespace {

std::string Hex(const unsigned char* bytes, size_t n) {
  static constexpr char kDigits[] = "0123456789abcdef";
  std::string out(2 * n, '0');
  for (size_t i = 0; i < n; ++i) {
    out[2 * i] = kDigits[bytes[i] >> 4];
    out[2 * i + 1] = kDigits[bytes[i] & 0xf];
  }
  return out;
}

}  // namespace

std::string Sha256Hex(std::string_view text) {
  std::array<unsigned char, EVP_MAX_MD_SIZE> digest{};
  unsigned int length = 0;
  EVP_Digest(text.data(), text.size(), digest.data(), &length, EVP_sha256(), nullptr);
  return Hex(digest.data(), length);
}

StatusOr<std::string> NewToken() {
  std::array<unsigned char, 32> bytes{};
  if (RAND_bytes(bytes.data(), static_cast<int>(bytes.size())) != 1) {
    return Internal("the system's random generator failed");
  }
  return "clb_" + Hex(bytes.data(), bytes.size());
}

std::string_view RoleName(v1::Role role) {
  switch (role) {
    case v1::ROLE_VIEWER: return "viewer";
    case v1::ROLE_OPERATOR: return "operator";
    case v1::ROLE_ADMIN: return "admin";
    default: return "none";
  }
}

std::optional<v1::Role> ParseRole(std::string_view name) {
  if (name == "viewer") return v1::ROLE_VIEWER;
  if (name == "operator") return v1::ROLE_OPERATOR;
  if (name == "admin") return v1::ROLE_ADMIN;
  return std::nullopt;
}

bool ConstantTimeEqual(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  return CRYPTO_memcmp(a.data(), b.data(), a.size()) == 0;
}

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

}  // namespace conelab::auth
