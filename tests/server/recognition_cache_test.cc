#include "server/recognition_cache.h"

#include <gtest/gtest.h>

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
