// SightingStore on a real database: one row per track holding its last
// state, found newest first by label, robot, frame and time, and aged out in
// bounded steps.
#include "storage/sighting_store.h"

#include <gtest/gtest.h>

#include "tests/storage/storage_backends.h"

namespace objmem::storage {
namespace {

using SightingStoreTest = StorageBackendTest;

Sighting MakeSighting(const std::string& robot, int64_t track,
                      const std::string& label, int64_t seen) {
  Sighting sighting;
  sighting.robot_id = robot;
  sighting.session = "kitchen";
  sighting.session_opened_unix_micros = 1'000;
  sighting.track_id = track;
  sighting.label = label;
  sighting.confidence = 0.75;
  sighting.frame = "map";
  sighting.position = {1.5, -0.25, 0.125 * static_cast<double>(track)};
  sighting.box_min = {1.4, -0.3, 0.0};
  sighting.box_max = {1.6, -0.2, 0.2};
  sighting.box_center = {1.5, -0.25, 0.1};
  sighting.box_orientation = {0.0, 0.0, 0.7071067811865476, 0.7071067811865476};
  sighting.box_extents = {0.2, 0.1, 0.2};
  sighting.first_stamp = 1.7e9 + 0.033;
  sighting.last_stamp = 1.7e9 + 1.0 / 3.0;
  sighting.first_seen_unix_micros = seen;
  sighting.last_seen_unix_micros = seen;
  return sighting;
}

std::vector<int64_t> TrackIds(const std::vector<Sighting>& sightings) {
  std::vector<int64_t> ids;
  for (const Sighting& sighting : sightings) ids.push_back(sighting.track_id);
  return ids;
}

TEST_P(SightingStoreTest, KeepsEachTracksLastStateAndItsFirstSeen) {
  Storage storage = Open();
  ASSERT_NE(storage.sightings, nullptr);
  Sighting first = MakeSighting("arm-1", 1, "cup", 10);
  ASSERT_TRUE(storage.sightings->Record({&first, 1}).ok());
  Sighting later = first;
  later.label = "mug";
  later.confidence = 0.5;
  later.position = {2.0, 0.0, 0.0};
  later.last_stamp += 5;
  later.first_seen_unix_micros = 40;  // a later writer's guess: not kept
  later.last_seen_unix_micros = 50;
  ASSERT_TRUE(storage.sightings->Record({&later, 1}).ok());

  absl::StatusOr<std::vector<Sighting>> found = storage.sightings->Find({});
  ASSERT_TRUE(found.ok()) << found.status();
  ASSERT_EQ(found->size(), 1u);
  const Sighting& kept = (*found)[0];
  EXPECT_EQ(kept.label, "mug");
  EXPECT_EQ(kept.confidence, 0.5);
  EXPECT_EQ(kept.position, later.position);
  EXPECT_EQ(kept.box_orientation, later.box_orientation);
  EXPECT_EQ(kept.box_extents, later.box_extents);
  EXPECT_EQ(kept.first_stamp, later.first_stamp);  // bit-exact
  EXPECT_EQ(kept.last_stamp, later.last_stamp);
  EXPECT_EQ(kept.first_seen_unix_micros, 10);
  EXPECT_EQ(kept.last_seen_unix_micros, 50);
  EXPECT_EQ(kept.frame, "map");
  EXPECT_EQ(kept.session, "kitchen");

  // The same name reopened is another session: its track 1 is another row.
  Sighting reopened = MakeSighting("arm-1", 1, "plate", 60);
  reopened.session_opened_unix_micros = 55;
  ASSERT_TRUE(storage.sightings->Record({&reopened, 1}).ok());
  found = storage.sightings->Find({});
  ASSERT_TRUE(found.ok());
  ASSERT_EQ(found->size(), 2u);
  EXPECT_EQ((*found)[0].label, "plate");
  EXPECT_EQ((*found)[1].label, "mug");
}

TEST_P(SightingStoreTest, FindsByLabelRobotFrameAndTimeNewestFirst) {
  Storage storage = Open();
  ASSERT_NE(storage.sightings, nullptr);
  std::vector<Sighting> sightings = {MakeSighting("arm-1", 1, "cup", 100),
                                     MakeSighting("arm-1", 2, "cup", 300),
                                     MakeSighting("arm-2", 3, "cup", 200),
                                     MakeSighting("arm-2", 4, "plate", 400)};
  sightings[2].frame = "odom";
  ASSERT_TRUE(storage.sightings->Record(sightings).ok());

  auto find = [&](SightingQuery query) {
    absl::StatusOr<std::vector<Sighting>> found =
        storage.sightings->Find(query);
    EXPECT_TRUE(found.ok()) << found.status();
    return found.ok() ? TrackIds(*found) : std::vector<int64_t>{};
  };
  SightingQuery query;
  EXPECT_EQ(find(query), (std::vector<int64_t>{4, 2, 3, 1}));
  query.label = "cup";
  EXPECT_EQ(find(query), (std::vector<int64_t>{2, 3, 1}));
  query.robot_id = "arm-2";
  EXPECT_EQ(find(query), (std::vector<int64_t>{3}));
  query.robot_id.clear();
  query.frame = "map";
  EXPECT_EQ(find(query), (std::vector<int64_t>{2, 1}));
  query.frame.clear();
  query.limit = 1;
  EXPECT_EQ(find(query), (std::vector<int64_t>{2}));
  query.label = "fork";
  EXPECT_EQ(find(query), (std::vector<int64_t>{}));
  SightingQuery window;
  window.since_unix_micros = 200;
  window.until_unix_micros = 400;
  EXPECT_EQ(find(window), (std::vector<int64_t>{2, 3}));
}

TEST_P(SightingStoreTest, RemovesTheOldInBoundedStepsAndKeepsTheRest) {
  Storage storage = Open();
  ASSERT_NE(storage.sightings, nullptr);
  std::vector<Sighting> sightings;
  for (int64_t track = 1; track <= 7; ++track) {
    sightings.push_back(MakeSighting("arm-1", track, "cup", track * 10));
  }
  ASSERT_TRUE(storage.sightings->Record(sightings).ok());
  // Older than 60: tracks 1..5, removed at most 2 at a time, oldest first.
  absl::StatusOr<int64_t> removed = storage.sightings->RemoveSeenBefore(60, 2);
  ASSERT_TRUE(removed.ok()) << removed.status();
  EXPECT_EQ(*removed, 2);
  absl::StatusOr<std::vector<Sighting>> left = storage.sightings->Find({});
  ASSERT_TRUE(left.ok());
  EXPECT_EQ(TrackIds(*left), (std::vector<int64_t>{7, 6, 5, 4, 3}));
  EXPECT_EQ(*storage.sightings->RemoveSeenBefore(60, 2), 2);
  EXPECT_EQ(*storage.sightings->RemoveSeenBefore(60, 2), 1);
  EXPECT_EQ(*storage.sightings->RemoveSeenBefore(60, 2), 0);

  // What is left is durable: a reopened store has it.
  storage = Storage{};
  Storage reopened = Open();
  ASSERT_NE(reopened.sightings, nullptr);
  left = reopened.sightings->Find({});
  ASSERT_TRUE(left.ok());
  EXPECT_EQ(TrackIds(*left), (std::vector<int64_t>{7, 6}));
}

OBJMEM_STORAGE_BACKENDS(SightingStoreTest);

}  // namespace
}  // namespace objmem::storage
