#include "server/recognition_cache.h"

#include <gtest/gtest.h>

#include <array>
#include <set>

namespace objmem::server {
namespace {

PointCloud CloudOf(float x) { return PointCloud{{x, 0, 0}, {}}; }

TEST(RecognitionCacheTest, ReturnsWhatWasStored) {
  RecognitionCache cache(10, std::chrono::seconds(60));
  const std::string id = cache.Put(CloudOf(1), ObjectView{{0.5f}, {}});
  EXPECT_EQ(id.size(), 32u);
  std::optional<RecognitionCache::Entry> entry = cache.Get(id);
  ASSERT_TRUE(entry.has_value());
  EXPECT_EQ(entry->cloud.xyz[0], 1.0f);
  EXPECT_EQ(entry->view.shape[0], 0.5f);
  EXPECT_FALSE(cache.Get("00000000000000000000000000000000").has_value());
}

TEST(RecognitionCacheTest, EvictsTheOldestBeyondCapacity) {
  RecognitionCache cache(3, std::chrono::seconds(60));
  std::vector<std::string> ids;
  for (int i = 0; i < 5; ++i) ids.push_back(cache.Put(CloudOf(i), {}));
  EXPECT_FALSE(cache.Get(ids[0]).has_value());
  EXPECT_FALSE(cache.Get(ids[1]).has_value());
  for (int i = 2; i < 5; ++i) {
    ASSERT_TRUE(cache.Get(ids[i]).has_value()) << i;
    EXPECT_EQ(cache.Get(ids[i])->cloud.xyz[0], static_cast<float>(i));
  }
  EXPECT_EQ(std::set<std::string>(ids.begin(), ids.end()).size(), 5u);
}

// On a clock of the test's: kept for exactly time_to_live, then gone.
TEST(RecognitionCacheTest, EntriesExpire) {
  RecognitionCache::Clock::time_point now{};
  RecognitionCache cache(10, std::chrono::seconds(1), "",
                         [&now] { return now; });
  const std::string first = cache.Put(CloudOf(1), {});
  now += std::chrono::milliseconds(600);
  const std::string second = cache.Put(CloudOf(2), {});
  now += std::chrono::milliseconds(400);  // first is 1 s old: still kept
  EXPECT_TRUE(cache.Get(first).has_value());
  now += std::chrono::milliseconds(1);
  EXPECT_FALSE(cache.Get(first).has_value());
  EXPECT_TRUE(cache.Get(second).has_value());
  now += std::chrono::milliseconds(600);
  EXPECT_FALSE(cache.Get(second).has_value());
}

// Ids name the replica that holds the view (what a Correct is forwarded
// by); an id without one, or malformed, names none.
TEST(RecognitionCacheTest, AnIdNamesItsReplica) {
  RecognitionCache cache(10, std::chrono::seconds(60), "a1b2c3");
  const std::string id = cache.Put(CloudOf(1), {});
  EXPECT_EQ(RecognitionCache::ReplicaOf(id), "a1b2c3");
  EXPECT_EQ(id.size(), std::string("a1b2c3.").size() + 32);
  RecognitionCache alone(10, std::chrono::seconds(60));
  EXPECT_EQ(RecognitionCache::ReplicaOf(alone.Put(CloudOf(1), {})), "");
  EXPECT_EQ(RecognitionCache::ReplicaOf(""), "");
  EXPECT_EQ(RecognitionCache::ReplicaOf(".abc"), "");
  EXPECT_EQ(RecognitionCache::ReplicaOf("r.s.t"), "r");
}

TEST(RecognitionCacheTest, CapacityZeroKeepsNothing) {
  RecognitionCache cache(0, std::chrono::seconds(60));
  EXPECT_FALSE(cache.Get(cache.Put(CloudOf(1), {})).has_value());
}

}  // namespace
}  // namespace objmem::server

namespace objmem::server {
namespace {

// 128 bits from a CSPRNG: never repeated, every digit hexadecimal.
TEST(RecognitionCacheTest, IdsAre128RandomBits) {
  std::set<std::string> ids;
  std::array<int, 16> digit_counts{};
  for (int i = 0; i < 5000; ++i) {
    const std::string id = RecognitionCache::NewId();
    ASSERT_EQ(id.size(), 32u);
    for (char c : id) {
      const size_t digit = std::string("0123456789abcdef").find(c);
      ASSERT_NE(digit, std::string::npos) << id;
      ++digit_counts[digit];
    }
    ids.insert(id);
  }
  EXPECT_EQ(ids.size(), 5000u);
  // 160,000 digits: each of the 16 near 10,000 (a counter or a 32-bit seed
  // stretched out would not be this even across all positions).
  for (int count : digit_counts) {
    EXPECT_GT(count, 9000);
    EXPECT_LT(count, 11000);
  }
}

}  // namespace
}  // namespace objmem::server
