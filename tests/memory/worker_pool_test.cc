#include "memory/worker_pool.h"

#include <gtest/gtest.h>

#include <atomic>
#include <thread>
#include <vector>

namespace objmem {
namespace {

TEST(WorkerPoolTest, RunsEveryIterationOnce) {
  WorkerPool pool(3);
  for (size_t count : {0, 1, 2, 7, 1000}) {
    std::vector<std::atomic<int>> calls(count);
    pool.ParallelFor(count, [&](size_t i) { calls[i].fetch_add(1); });
    for (size_t i = 0; i < count; ++i) {
      EXPECT_EQ(calls[i].load(), 1) << "count " << count << " i " << i;
    }
  }
}

// Many callers at once, each loop finished before its call returns, and a
// pool without helpers runs everything on the caller.
TEST(WorkerPoolTest, ConcurrentCallersEachGetTheirLoop) {
  for (size_t helpers : {0, 1, 2}) {
    WorkerPool pool(helpers);
    std::vector<std::thread> callers;
    std::atomic<int> wrong{0};
    for (int c = 0; c < 8; ++c) {
      callers.emplace_back([&, c] {
        for (int round = 0; round < 50; ++round) {
          const size_t count = 1 + (c * 7 + round) % 40;
          std::vector<int> seen(count, 0);  // written by one thread each
          pool.ParallelFor(count, [&](size_t i) { seen[i] += 1; });
          for (int s : seen) wrong += s != 1;
        }
      });
    }
    for (std::thread& t : callers) t.join();
    EXPECT_EQ(wrong.load(), 0) << helpers << " helpers";
  }
}

TEST(WorkerPoolTest, UsesTheHelpers) {
  WorkerPool pool(1);
  std::atomic<int> running{0}, overlapped{0};
  pool.ParallelFor(2, [&](size_t) {
    // Both iterations wait for each other: they can only finish when the
    // helper runs one while the caller runs the other.
    running.fetch_add(1);
    for (int spin = 0; spin < 2000 && running.load() < 2; ++spin) {
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    overlapped += running.load() == 2;
  });
  EXPECT_EQ(overlapped.load(), 2);
}

}  // namespace
}  // namespace objmem
