// SightingRecorder over a real SQLite store: noted sightings reach the
// store on the recorder's own thread within its write interval, a track's
// newest state wins, and sightings older than the retention are removed.
#include "server/sighting_recorder.h"

#include <gtest/gtest.h>

#include <atomic>
#include <thread>

#include "storage/storage.h"
#include "tests/test_data.h"

namespace objmem::server {
namespace {

struct Store {
  Store() {
    storage::StorageLocation location;
    location.data_dir = dir.path();
    absl::StatusOr<storage::Storage> opened = storage::OpenStorage(location);
    EXPECT_TRUE(opened.ok()) << opened.status();
    storage = *std::move(opened);
  }
  testing::TempDir dir;
  storage::Storage storage;
};

storage::Sighting Track(int64_t id, const std::string& label, double stamp) {
  storage::Sighting sighting;
  sighting.robot_id = "arm-1";
  sighting.session = "desk";
  sighting.session_opened_unix_micros = 7;
  sighting.track_id = id;
  sighting.label = label;
  sighting.first_stamp = 100;
  sighting.last_stamp = stamp;
  return sighting;
}

TEST(SightingRecorderTest, TheThreadWritesTheNewestStateOfEachTrack) {
  Store store;
  SightingOptions options;
  options.write_interval = std::chrono::milliseconds(50);
  SightingRecorder recorder(*store.storage.sightings, options);
  recorder.Note({Track(1, "cup", 101), Track(2, "plate", 101)});
  recorder.Note({Track(1, "mug", 102.5)});
  // Read from the store itself, not through the recorder's Find.
  std::vector<storage::Sighting> stored;
  for (int wait = 0; wait < 200 && stored.size() < 2; ++wait) {
    std::this_thread::sleep_for(std::chrono::milliseconds(25));
    absl::StatusOr<std::vector<storage::Sighting>> found =
        store.storage.sightings->Find({});
    ASSERT_TRUE(found.ok()) << found.status();
    stored = *found;
  }
  ASSERT_EQ(stored.size(), 2u);
  EXPECT_EQ(recorder.pending(), 0u);
  for (const storage::Sighting& sighting : stored) {
    if (sighting.track_id == 1) {
      EXPECT_EQ(sighting.label, "mug");
      EXPECT_EQ(sighting.last_stamp, 102.5);
      EXPECT_EQ(
          sighting.last_seen_unix_micros - sighting.first_seen_unix_micros,
          2'500'000);
    } else {
      EXPECT_EQ(sighting.label, "plate");
    }
  }
}

TEST(SightingRecorderTest, FindReadsBackAtOnceAndRetentionRemovesTheOld) {
  Store store;
  std::atomic<int64_t> hours{1'000'000};
  SightingOptions options;
  options.retention = std::chrono::hours(24);
  options.write_interval = std::chrono::hours(1);  // the test flushes
  SightingRecorder recorder(*store.storage.sightings, options, [&hours] {
    return SightingRecorder::Clock::time_point(std::chrono::hours(hours));
  });
  recorder.Note({Track(1, "cup", 101)});
  hours += 20;
  recorder.Note({Track(2, "plate", 101)});
  absl::StatusOr<std::vector<storage::Sighting>> found = recorder.Find({});
  ASSERT_TRUE(found.ok()) << found.status();
  ASSERT_EQ(found->size(), 2u);  // written by Find, newest first
  EXPECT_EQ((*found)[0].track_id, 2);
  hours += 5;  // track 1 was last seen 25 h ago, track 2 5 h ago
  ASSERT_TRUE(recorder.Flush().ok());
  found = store.storage.sightings->Find({});
  ASSERT_TRUE(found.ok());
  ASSERT_EQ(found->size(), 1u);
  EXPECT_EQ((*found)[0].track_id, 2);
}

TEST(SightingRecorderTest, ExpiredSightingsGoInBoundedStepsAllOfThem) {
  Store store;
  std::atomic<int64_t> hours{1'000'000};
  SightingOptions options;
  options.write_interval = std::chrono::hours(1);
  SightingRecorder recorder(*store.storage.sightings, options, [&hours] {
    return SightingRecorder::Clock::time_point(std::chrono::hours(hours));
  });
  std::vector<storage::Sighting> many;
  for (int id = 0; id < 3 * kSightingRemovalStep + 7; ++id) {
    many.push_back(Track(id, "cup", 101));
  }
  recorder.Note(many);
  ASSERT_TRUE(recorder.Flush().ok());
  storage::SightingQuery all;
  all.limit = 10'000;
  EXPECT_EQ(store.storage.sightings->Find(all)->size(), many.size());
  hours += 25;
  ASSERT_TRUE(recorder.Flush().ok());
  EXPECT_TRUE(store.storage.sightings->Find(all)->empty());
}

}  // namespace
}  // namespace objmem::server
