// FairQueue: beyond its slots, robots take turns, one call each, so a
// robot's backlog waits behind its own calls; a waiting call is posted,
// never run on Done's caller's stack.
#include "server/fair_queue.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace objmem::server {
namespace {

TEST(FairQueueTest, RobotsTakeTurnsBeyondTheSlots) {
  std::vector<FairQueue::Task> posted;
  FairQueue queue(
      1, [&](FairQueue::Task task) { posted.push_back(std::move(task)); });
  std::vector<std::string> ran;
  const auto call = [&](const std::string& name) {
    return [&ran, name] { ran.push_back(name); };
  };
  queue.Run("flood", call("flood-1"));  // a free slot: at once
  EXPECT_EQ(ran, (std::vector<std::string>{"flood-1"}));
  for (int i = 2; i <= 4; ++i) {
    queue.Run("flood", call("flood-" + std::to_string(i)));
  }
  queue.Run("polite", call("polite-1"));
  queue.Run("polite", call("polite-2"));
  EXPECT_EQ(queue.waiting(), 5u);
  EXPECT_EQ(ran.size(), 1u);
  // Each Done passes the slot on: flood's backlog, then polite's turn.
  std::vector<std::string> order;
  for (int i = 0; i < 5; ++i) {
    queue.Done();
    ASSERT_EQ(posted.size(), 1u) << "posted, not run on Done's stack";
    EXPECT_EQ(ran.size(), 1u + i);
    FairQueue::Task next = std::move(posted.back());
    posted.clear();
    next();
    order.push_back(ran.back());
  }
  EXPECT_EQ(order, (std::vector<std::string>{"flood-2", "polite-1", "flood-3",
                                             "polite-2", "flood-4"}));
  EXPECT_EQ(queue.waiting(), 0u);
  // The last Done frees the slot: the next call runs at once again.
  queue.Done();
  EXPECT_TRUE(posted.empty());
  queue.Run("polite", call("polite-3"));
  EXPECT_EQ(ran.back(), "polite-3");
}

TEST(FairQueueTest, CallsRunAtOnceWhileSlotsAreFree) {
  FairQueue queue(3, [](FairQueue::Task) { FAIL() << "nothing waits"; });
  int ran = 0;
  for (int i = 0; i < 3; ++i) queue.Run("one", [&ran] { ++ran; });
  EXPECT_EQ(ran, 3);
  EXPECT_EQ(queue.waiting(), 0u);
}

}  // namespace
}  // namespace objmem::server
