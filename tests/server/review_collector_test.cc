// ReviewCollector on a real SQLite review queue: the most useful answer of
// each question is offered, the queue's floor then decides what is wanted,
// many threads keep at once (the global most useful survive), and the
// samples keep to their rate.
#include "server/review_collector.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <random>
#include <thread>
#include <vector>

#include "absl/strings/str_cat.h"
#include "storage/storage.h"
#include "tests/test_data.h"

namespace objmem::server {
namespace {

storage::Storage OpenQueue(const testing::TempDir& dir) {
  storage::StorageLocation location;
  location.data_dir = dir.path();
  absl::StatusOr<storage::Storage> storage = storage::OpenStorage(location);
  EXPECT_TRUE(storage.ok()) << storage.status();
  return storage.ok() ? *std::move(storage) : storage::Storage{};
}

storage::ReviewEntry Answer(const std::string& key, double usefulness) {
  storage::ReviewEntry entry;
  entry.robot_id = "cam";
  entry.usefulness = usefulness;
  entry.label = "mug";
  entry.key = key;
  entry.cloud.xyz = {0.1f, 0.2f, 0.3f};
  return entry;
}

std::vector<double> Usefulness(storage::ReviewQueue& queue, int limit) {
  absl::StatusOr<std::vector<storage::ReviewEntry>> listed =
      queue.List({false, limit});
  EXPECT_TRUE(listed.ok()) << listed.status();
  std::vector<double> values;
  if (listed.ok()) {
    for (const storage::ReviewEntry& e : *listed)
      values.push_back(e.usefulness);
  }
  return values;
}

// The thread offers only when asked: a write interval longer than a test.
ReviewOptions Options(int capacity) {
  ReviewOptions options;
  options.capacity = capacity;
  options.write_interval = std::chrono::hours(1);
  return options;
}

TEST(ReviewCollectorTest, OffersTheMostUsefulPerQuestionThenWantsOnlyBetter) {
  testing::TempDir dir;
  storage::Storage storage = OpenQueue(dir);
  ReviewCollector collector(*storage.review, Options(3), "replica-a");
  EXPECT_TRUE(collector.Wanted(0.01));  // an empty queue wants anything
  for (int i = 1; i <= 5; ++i) {
    collector.Keep(Answer(absl::StrCat("k", i), 0.1 * i));
  }
  collector.Keep(Answer("k1", 0.9));   // the same question, more useful
  collector.Keep(Answer("k5", 0.05));  // less useful: kept as it was
  ASSERT_TRUE(collector.Flush().ok());
  const std::vector<double> kept = Usefulness(*storage.review, 10);
  ASSERT_EQ(kept.size(), 3u);
  EXPECT_DOUBLE_EQ(kept[0], 0.9);
  EXPECT_DOUBLE_EQ(kept[1], 0.5);
  EXPECT_DOUBLE_EQ(kept[2], 0.4);
  // Full: only what beats the least useful kept is wanted.
  EXPECT_FALSE(collector.Wanted(0.3));
  EXPECT_FALSE(collector.Wanted(0.4));
  EXPECT_TRUE(collector.Wanted(0.45));
  absl::StatusOr<std::vector<storage::ReviewEntry>> listed =
      storage.review->List({false, 1});
  ASSERT_TRUE(listed.ok());
  EXPECT_EQ(listed->front().replica_id, "replica-a");
  EXPECT_EQ(listed->front().point_count, 1);
  EXPECT_GT(listed->front().unix_micros, 0);
}

TEST(ReviewCollectorTest, ManyThreadsKeepAtOnceAndTheMostUsefulSurvive) {
  testing::TempDir dir;
  storage::Storage storage = OpenQueue(dir);
  constexpr int kCapacity = 50;
  ReviewCollector collector(*storage.review, Options(kCapacity), "replica-a");
  std::vector<double> offered;
  std::mutex offered_mutex;
  std::atomic<bool> done{false};
  std::thread flusher([&] {
    while (!done) {
      (void)collector.Flush();
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
  });
  std::vector<std::thread> robots;
  for (int r = 0; r < 4; ++r) {
    robots.emplace_back([&, r] {
      std::mt19937 random(r);
      std::uniform_real_distribution<double> u(0.0, 1.0);
      for (int i = 0; i < 500; ++i) {
        const double usefulness = u(random);
        {
          std::lock_guard lock(offered_mutex);
          offered.push_back(usefulness);
        }
        if (collector.Wanted(usefulness)) {
          collector.Keep(Answer(absl::StrCat(r, ":", i), usefulness));
        }
      }
    });
  }
  for (std::thread& t : robots) t.join();
  done = true;
  flusher.join();
  ASSERT_TRUE(collector.Flush().ok());
  std::sort(offered.rbegin(), offered.rend());
  offered.resize(kCapacity);
  const std::vector<double> kept = Usefulness(*storage.review, kCapacity);
  ASSERT_EQ(kept.size(), offered.size());
  for (size_t i = 0; i < kept.size(); ++i) {
    EXPECT_NEAR(kept[i], offered[i], 1e-6) << i;  // stored in millionths
  }
}

TEST(ReviewCollectorTest, SamplesKeepToTheirRateAndNoneWhenOff) {
  testing::TempDir dir;
  storage::Storage storage = OpenQueue(dir);
  ReviewOptions options = Options(10);
  options.samples_per_second = 10;
  ReviewCollector sampled(*storage.review, options, "replica-a");
  int taken = 0;
  for (int i = 0; i < 1000; ++i) taken += sampled.Sample();
  // A second's worth at once, and no more within the loop's time.
  EXPECT_GE(taken, 10);
  EXPECT_LE(taken, 12);
  ReviewCollector off(*storage.review, Options(0), "replica-a");
  EXPECT_FALSE(off.Sample());
  EXPECT_FALSE(off.Wanted(1.0));
}

}  // namespace
}  // namespace objmem::server
