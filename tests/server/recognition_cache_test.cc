#include "server/recognition_cache.h"

#include <gtest/gtest.h>

#include <array>
#include <cctype>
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

// Entries found by their slot's number after many evictions and expiries:
// exactly the newest `capacity` unexpired ones, each with its own cloud.
TEST(RecognitionCacheTest, FindsEachEntryAfterManyEvictions) {
  RecognitionCache::Clock::time_point now{};
  RecognitionCache cache(7, std::chrono::seconds(10), "r1",
                         [&now] { return now; });
  std::vector<std::string> ids;
  for (int i = 0; i < 100; ++i) {
    ids.push_back(cache.Put(CloudOf(static_cast<float>(i)), {}));
    now += std::chrono::seconds(1);
    if (i == 60) now += std::chrono::seconds(30);  // 0..60 expire
  }
  for (int i = 0; i < 100; ++i) {
    const std::optional<RecognitionCache::Entry> entry = cache.Get(ids[i]);
    ASSERT_EQ(entry.has_value(), i >= 93) << i;
    if (entry) {
      EXPECT_EQ(entry->cloud.xyz[0], static_cast<float>(i));
    }
  }
  now += std::chrono::seconds(30);  // every entry expires
  for (const std::string& id : ids) EXPECT_FALSE(cache.Get(id).has_value());
  const std::string fresh = cache.Put(CloudOf(7), {});
  ASSERT_TRUE(cache.Get(fresh).has_value());
  EXPECT_EQ(cache.Get(fresh)->cloud.xyz[0], 7.0f);
}

// What is not an id of this cache's form misses, and changes nothing.
TEST(RecognitionCacheTest, MalformedIdsMiss) {
  RecognitionCache cache(10, std::chrono::seconds(60), "r1");
  const std::string id = cache.Put(CloudOf(1), {});
  const std::string hex = id.substr(3);
  std::string upper = id;
  for (size_t i = 3; i < upper.size(); ++i) upper[i] = std::toupper(upper[i]);
  for (const std::string& bad :
       {hex, "r2." + hex, "r1" + hex, "r1." + hex.substr(1), id + "0",
        "r1." + hex.substr(0, 31) + "g", std::string(id).replace(3, 1, "\0", 1),
        std::string("r1."), std::string()}) {
    EXPECT_FALSE(cache.Get(bad).has_value()) << bad;
  }
  if (upper != id) {
    EXPECT_FALSE(cache.Get(upper).has_value());
  }
  ASSERT_TRUE(cache.Get(id).has_value());
  EXPECT_EQ(cache.Get(id)->cloud.xyz[0], 1.0f);
}

TEST(RecognitionCacheTest, CapacityZeroKeepsNothing) {
  RecognitionCache cache(0, std::chrono::seconds(60));
  EXPECT_FALSE(cache.Get(cache.Put(CloudOf(1), {})).has_value());
}

}  // namespace
}  // namespace objmem::server

namespace objmem::server {
namespace {

// 128 bits from a CSPRNG: never repeated, every digit hexadecimal, over
// many draws of RAND_bytes.
TEST(RecognitionCacheTest, IdsAre128RandomBits) {
  RecognitionCache cache(10, std::chrono::seconds(60));
  std::set<std::string> ids;
  std::array<int, 16> digit_counts{};
  static_assert(5000 > 10 * RecognitionCache::kIdsPerDraw);
  for (int i = 0; i < 5000; ++i) {
    const std::string id = cache.Put(CloudOf(1), {});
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
