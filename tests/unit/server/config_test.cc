// The server's configuration: plaintext is for loopback only — every address the listen host
// resolves to is checked (a resolver stands in for DNS here) — and the safety bounds a campaign
// may only tighten have defaults and ranges.
#include <gtest/gtest.h>

#include "server/config.h"

namespace conelab::server {
namespace {

HostResolver Fixed(std::vector<std::string> addresses) {
  return [addresses](const std::string&) { return addresses; };
}

TEST(Config, PlaintextNeedsEveryResolvedAddressOnLoopback) {
  EXPECT_TRUE(IsLoopbackListen("127.0.0.1:0", NumericResolve));
  EXPECT_TRUE(IsLoopbackListen("127.5.6.7:50051", NumericResolve));
  EXPECT_TRUE(IsLoopbackListen("[::1]:0", NumericResolve));
  EXPECT_FALSE(IsLoopbackListen("0.0.0.0:0", NumericResolve));
  EXPECT_FALSE(IsLoopbackListen("[::]:0", NumericResolve));
  EXPECT_FALSE(IsLoopbackListen(":50051", NumericResolve));
  EXPECT_FALSE(IsLoopbackListen("10.1.2.3:0", NumericResolve));
  EXPECT_FALSE(IsLoopbackListen("[::ffff:10.1.2.3]:0", NumericResolve));
  // A name is what it resolves to: "localhost" pointing elsewhere, or only partly loopback, is
  // refused; one resolving to nothing is refused.
  EXPECT_TRUE(IsLoopbackListen("localhost:0", Fixed({"127.0.0.1", "::1"})));
  EXPECT_FALSE(IsLoopbackListen("localhost:0", Fixed({"192.0.2.7"})));
  EXPECT_FALSE(IsLoopbackListen("rig.lab:0", Fixed({"127.0.0.1", "192.0.2.7"})));
  EXPECT_FALSE(IsLoopbackListen("nowhere:0", Fixed({})));

  v1::RigConfig c;
  c.set_plaintext(true);
  c.set_listen("localhost:0");
  const Status refused = ResolveConfig(&c, "host", Fixed({"192.0.2.7"}));
  EXPECT_EQ(refused.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(refused.message().find("loopback"), std::string::npos) << refused.message();
}

TEST(Config, SafetyBoundsHaveDefaultsAndRanges) {
  v1::RigConfig c;
  c.set_plaintext(true);
  ASSERT_TRUE(ResolveConfig(&c, "host", NumericResolve).ok());
  EXPECT_DOUBLE_EQ(c.safety().max_tracking_error_m(), 0.03);
  EXPECT_DOUBLE_EQ(c.safety().stroke_margin_m(), 0.002);
  EXPECT_DOUBLE_EQ(c.safety().max_point_duration_s(), 3600.0);
  EXPECT_DOUBLE_EQ(c.safety().max_campaign_motion_s(), 86400.0);
  EXPECT_EQ(c.limits().max_watch_streams_per_caller(), 16);
  struct Case {
    void (*set)(v1::SafetyLimits*);
    const char* field;
  };
  for (const Case& k : std::vector<Case>{
           {[](v1::SafetyLimits* s) { s->set_max_tracking_error_m(1.0); }, "safety.max_tracking_error_m"},
           {[](v1::SafetyLimits* s) { s->set_max_tracking_error_m(-0.01); }, "safety.max_tracking_error_m"},
           {[](v1::SafetyLimits* s) { s->set_stroke_margin_m(0.5); }, "safety.stroke_margin_m"},
           {[](v1::SafetyLimits* s) { s->set_max_point_duration_s(1e300); }, "safety.max_point_duration_s"},
           {[](v1::SafetyLimits* s) { s->set_max_campaign_motion_s(-1); }, "safety.max_campaign_motion_s"},
       }) {
    v1::RigConfig bad;
    bad.set_plaintext(true);
    k.set(bad.mutable_safety());
    const Status s = ResolveConfig(&bad, "host", NumericResolve);
    EXPECT_EQ(s.code(), StatusCode::kInvalidArgument) << k.field;
    EXPECT_NE(s.message().find(k.field), std::string::npos) << s.message();
  }
}

}  // namespace
}  // namespace conelab::server
