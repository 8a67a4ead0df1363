#include <gtest/gtest.h>
#include <grpcpp/grpcpp.h>
#include <grpcpp/test/server_context_test_spouse.h>

#include "server/auth.h"
#include "auth/token.h"

namespace conelab::server {
using auth::NewToken;
using auth::Sha256Hex;
using auth::ValidateTokens;
namespace {

TEST(Sha256Hex, MatchesTheFipsVectors) {
  // FIPS 180-2 appendix B.1 and the empty message.
  EXPECT_EQ(Sha256Hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(Sha256Hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
}

TEST(NewToken, IsLongRandomAndPrefixed) {
  const StatusOr<std::string> a = NewToken(), b = NewToken();
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_EQ(a->size(), 4u + 64u);
  EXPECT_EQ(a->rfind("clb_", 0), 0u);
  EXPECT_NE(*a, *b);
}

v1::TokenEntry Entry(const std::string& name, v1::Role role, const std::string& token) {
  v1::TokenEntry e;
  e.set_name(name);
  e.set_role(role);
  e.set_sha256_hex(Sha256Hex(token));
  return e;
}

TEST(ValidateTokens, NamesTheBadEntry) {
  google::protobuf::RepeatedPtrField<v1::TokenEntry> tokens;
  *tokens.Add() = Entry("a", v1::ROLE_VIEWER, "t1");
  EXPECT_TRUE(ValidateTokens(tokens).ok());
  *tokens.Add() = Entry("a", v1::ROLE_ADMIN, "t2");
  EXPECT_NE(ValidateTokens(tokens).message().find("tokens[1].name 'a' is used twice"), std::string::npos);
  tokens[1].set_name("b");
  tokens[1].set_sha256_hex("ABC");
  EXPECT_NE(ValidateTokens(tokens).message().find("tokens[1].sha256_hex"), std::string::npos);
  tokens[1].set_sha256_hex(Sha256Hex("t2"));
  tokens[1].set_role(v1::ROLE_UNSPECIFIED);
  EXPECT_NE(ValidateTokens(tokens).message().find("tokens[1].role"), std::string::npos);
}

class AuthorizerTest : public ::testing::Test {
 protected:
  StatusOr<Caller> Call(const std::string& authorization, v1::Role needed) {
    grpc::ServerContext context;
    grpc::testing::ServerContextTestSpouse spouse(&context);
    if (!authorization.empty()) spouse.AddClientMetadata("authorization", authorization);
    return authorizer_.Check(context, needed, "SubmitCampaign");
  }
  Authorizer authorizer_{{Entry("vic", v1::ROLE_VIEWER, "tv"), Entry("op", v1::ROLE_OPERATOR, "to")}};
};

TEST_F(AuthorizerTest, KnownTokensGetTheirRoleOthersAreRefused) {
  EXPECT_EQ(Call("Bearer to", v1::ROLE_OPERATOR)->name, "op");
  EXPECT_EQ(Call("Bearer tv", v1::ROLE_VIEWER)->role, v1::ROLE_VIEWER);
  EXPECT_EQ(Call("", v1::ROLE_VIEWER).status().code(), StatusCode::kUnauthenticated);
  EXPECT_EQ(Call("Bearer nope", v1::ROLE_VIEWER).status().code(), StatusCode::kUnauthenticated);
  EXPECT_EQ(Call("Basic to", v1::ROLE_VIEWER).status().code(), StatusCode::kUnauthenticated);
  const StatusOr<Caller> weak = Call("Bearer tv", v1::ROLE_OPERATOR);
  EXPECT_EQ(weak.status().code(), StatusCode::kPermissionDenied);
  EXPECT_NE(weak.status().message().find("SubmitCampaign needs the operator role; 'vic' is viewer"),
            std::string::npos) << weak.status().message();
  // The token itself never appears in a refusal.
  EXPECT_EQ(Call("Bearer secret-token", v1::ROLE_VIEWER).status().message().find("secret"),
            std::string::npos);
}

TEST(Authorizer, WithoutTokensEveryCallerIsTheAnonymousAdmin) {
  const Authorizer open({});
  grpc::ServerContext context;
  const StatusOr<Caller> c = open.Check(context, v1::ROLE_ADMIN, "ResetFaults");
  ASSERT_TRUE(c.ok());
  EXPECT_EQ(c->name, "anonymous");
}

}  // namespace
}  // namespace conelab::server
