#include "server/recognition_cache.h"

#include <gtest/gtest.h>

#include <array>
#include <set>
#include <thread>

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

TEST(RecognitionCacheTest, EntriesExpire) {
  RecognitionCache cache(10, std::chrono::seconds(1));
  const std::string id = cache.Put(CloudOf(1), {});
  EXPECT_TRUE(cache.Get(id).has_value());
  std::this_thread::sleep_for(std::chrono::milliseconds(1200));
  EXPECT_FALSE(cache.Get(id).has_value());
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
