#include <gtest/gtest.h>

#include "server/scheduler.h"

namespace conelab::server {
namespace {

TEST(EventQueue, DeliversInOrderWithinItsCapacity) {
  EventQueue q(3);
  for (int i = 0; i < 3; ++i) {
    v1::CampaignEvent e;
    e.set_runs_done(i);
    q.Push(e);
  }
  v1::CampaignEvent e;
  for (int i = 0; i < 3; ++i) {
    ASSERT_TRUE(q.Pop(&e, 0));
    EXPECT_EQ(e.runs_done(), i);
  }
  EXPECT_FALSE(q.Pop(&e, 1));
  EXPECT_FALSE(q.overflowed());
}

TEST(EventQueue, ASlowWatcherIsCutOffNotBuffered) {
  // GIVEN a watcher that reads nothing
  EventQueue q(100);
  // WHEN far more events arrive than it may lag behind by
  for (int i = 0; i < 10000; ++i) q.Push(v1::CampaignEvent());
  // THEN it is cut off: overflowed, closed, and holding nothing
  EXPECT_TRUE(q.overflowed());
  EXPECT_TRUE(q.closed());
  v1::CampaignEvent e;
  EXPECT_FALSE(q.Pop(&e, 0));
}

}  // namespace
}  // namespace conelab::server
