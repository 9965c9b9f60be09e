// AppliedVersion without a server: waiters run once their version is
// applied or at their deadline, in any order of arrival, on its own thread
// (never on the one that advances), and all of them at destruction.
#include "server/applied_version.h"

#include <gtest/gtest.h>

#include <future>
#include <thread>
#include <vector>

namespace objmem::server {
namespace {

using std::chrono::milliseconds;
using std::chrono::steady_clock;

constexpr milliseconds kLong(60'000);

TEST(AppliedVersionTest, AdvancesForwardOnlyAndTracksTheHead) {
  AppliedVersion version;
  EXPECT_EQ(version.applied(), 0);
  version.Advance(5);
  version.Advance(3);
  EXPECT_EQ(version.applied(), 5);
  EXPECT_EQ(version.known_head(), 5);
  version.SawHead(9);
  version.SawHead(7);
  EXPECT_EQ(version.known_head(), 9);
  EXPECT_EQ(version.applied(), 5);
}

TEST(AppliedVersionTest, AnAppliedVersionAnswersAtOnceOnTheCaller) {
  AppliedVersion version;
  version.Advance(4);
  std::thread::id ran_on;
  absl::Status status = absl::UnknownError("not run");
  version.WhenApplied(4, steady_clock::now() + kLong, [&](absl::Status s) {
    ran_on = std::this_thread::get_id();
    status = s;
  });
  EXPECT_TRUE(status.ok()) << status;
  EXPECT_EQ(ran_on, std::this_thread::get_id());
}

// Each test declares the state its waiters touch before the AppliedVersion,
// whose destructor joins its thread: the waiters never outlive that state.

TEST(AppliedVersionTest, WaitersRunInVersionOrderOffTheAdvancingThread) {
  std::mutex mutex;
  std::vector<int64_t> order;
  std::vector<std::thread::id> threads;
  std::promise<void> all_done;
  AppliedVersion version;
  for (int64_t v : {3, 1, 2}) {
    version.WhenApplied(v, steady_clock::now() + kLong, [&, v](absl::Status s) {
      EXPECT_TRUE(s.ok()) << s;
      std::lock_guard lock(mutex);
      order.push_back(v);
      threads.push_back(std::this_thread::get_id());
      if (order.size() == 3) all_done.set_value();
    });
  }
  for (int64_t v = 1; v <= 3; ++v) {
    version.Advance(v);
    // Only the waiters that version satisfies.
    for (int i = 0; i < 1000; ++i) {
      {
        std::lock_guard lock(mutex);
        if (order.size() == static_cast<size_t>(v)) break;
      }
      std::this_thread::sleep_for(milliseconds(1));
    }
    std::lock_guard lock(mutex);
    ASSERT_EQ(order.size(), static_cast<size_t>(v));
  }
  all_done.get_future().wait();
  EXPECT_EQ(order, (std::vector<int64_t>{1, 2, 3}));
  for (std::thread::id id : threads) EXPECT_NE(id, std::this_thread::get_id());
}

TEST(AppliedVersionTest, ASlowWaiterDoesNotHoldUpAdvance) {
  std::promise<void> release;
  std::shared_future<void> released = release.get_future().share();
  std::promise<void> entered;
  AppliedVersion version;
  version.WhenApplied(1, steady_clock::now() + kLong, [&](absl::Status) {
    entered.set_value();
    released.wait();  // blocks until the test has advanced twice more
  });
  version.Advance(1);
  entered.get_future().wait();
  // Advance returns while the waiter still runs: it never runs waiters. Were
  // it to wait for this one, it would never return (the waiter is released
  // only after): kLong turns that hang into a failure.
  std::future<void> advanced = std::async(std::launch::async, [&] {
    version.Advance(2);
    version.Advance(3);
  });
  const bool returned = advanced.wait_for(kLong) == std::future_status::ready;
  release.set_value();
  EXPECT_TRUE(returned) << "Advance waited for a waiter";
  advanced.wait();
  EXPECT_EQ(version.applied(), 3);
}

TEST(AppliedVersionTest, ADeadlineFailsTheWaiterNamingBothVersions) {
  std::promise<absl::Status> done;
  AppliedVersion version;
  version.Advance(2);
  const auto start = steady_clock::now();
  version.WhenApplied(7, steady_clock::now() + milliseconds(50),
                      [&](absl::Status s) { done.set_value(s); });
  const absl::Status status = done.get_future().get();
  EXPECT_GE(steady_clock::now() - start, milliseconds(50));
  EXPECT_EQ(status.code(), absl::StatusCode::kUnavailable);
  EXPECT_EQ(status.message(), "replica behind: applied 2, requested 7");
  // A later advance finds no waiter left to run twice.
  version.Advance(7);
}

TEST(AppliedVersionTest, TheEarliestDeadlineComesFirst) {
  std::mutex mutex;
  std::vector<int> order;
  std::promise<void> both;
  AppliedVersion version;
  const auto now = steady_clock::now();
  version.WhenApplied(9, now + milliseconds(300), [&](absl::Status) {
    std::lock_guard lock(mutex);
    order.push_back(300);
    if (order.size() == 2) both.set_value();
  });
  version.WhenApplied(9, now + milliseconds(20), [&](absl::Status) {
    std::lock_guard lock(mutex);
    order.push_back(20);
    if (order.size() == 2) both.set_value();
  });
  both.get_future().wait();
  EXPECT_EQ(order, (std::vector<int>{20, 300}));
}

TEST(AppliedVersionTest, DestructionFailsEveryWaiterLeft) {
  std::vector<absl::Status> statuses;
  {
    AppliedVersion version;
    for (int v = 1; v <= 3; ++v) {
      version.WhenApplied(10 + v, steady_clock::now() + kLong,
                          [&](absl::Status s) { statuses.push_back(s); });
    }
  }
  ASSERT_EQ(statuses.size(), 3u);
  for (const absl::Status& s : statuses) {
    EXPECT_EQ(s.code(), absl::StatusCode::kUnavailable);
  }
}

}  // namespace
}  // namespace objmem::server
