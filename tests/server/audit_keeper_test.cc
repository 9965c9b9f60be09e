// AuditKeeper on a real SQLite trail: records past the retention are
// removed (at start and on demand), the rest kept; zero keeps everything.
#include "server/audit_keeper.h"

#include <gtest/gtest.h>

#include <chrono>
#include <vector>

#include "memory/instance.h"
#include "storage/storage.h"
#include "tests/test_data.h"

namespace objmem::server {
namespace {

using Clock = AuditKeeper::Clock;
using std::chrono::hours;

// A memory whose trail holds three teaches, made 400 days, 10 days and 0
// days before `now`.
storage::Storage ThreeTeaches(const testing::TempDir& dir,
                              Clock::time_point now) {
  storage::StorageLocation location;
  location.data_dir = dir.path();
  absl::StatusOr<storage::Storage> storage = storage::OpenStorage(location);
  EXPECT_TRUE(storage.ok()) << storage.status();
  const storage::Requester cam{"cam", ""};
  std::vector<Instance> instances(3);
  PointCloud cloud;
  cloud.xyz = {0.1f, 0.2f, 0.3f};
  std::vector<storage::Insertion> insertions;
  const int days[] = {400, 10, 0};
  for (int i = 0; i < 3; ++i) {
    instances[i].label = "mug";
    instances[i].view.shape = {0.5f, 0.25f};
    instances[i].view.color = {0.125f};
    instances[i].provenance = {"cam", UnixMicros(now - hours(24 * days[i])),
                               LearningEvent::kTeach};
    insertions.push_back({&instances[i], &cloud, &cam});
  }
  EXPECT_TRUE(storage->memory->CommitInserts(insertions).ok());
  return *std::move(storage);
}

size_t Count(storage::AuditTrail& trail) {
  absl::StatusOr<std::vector<storage::AuditRecord>> records = trail.Find({});
  EXPECT_TRUE(records.ok()) << records.status();
  return records.ok() ? records->size() : 0;
}

TEST(AuditKeeperTest, RecordsPastTheRetentionAreRemoved) {
  testing::TempDir dir;
  const Clock::time_point now = Clock::now();
  storage::Storage storage = ThreeTeaches(dir, now);
  AuditKeeper keeper(*storage.audit, AuditOptions{.retention = hours(24 * 365)},
                     [now] { return now; });
  // The keeper's thread removes at start too; either way, once this returns
  // the record of 400 days ago is gone and the others stay.
  ASSERT_TRUE(keeper.RemoveExpired().ok());
  EXPECT_EQ(Count(*storage.audit), 2u);
  // A year on, the one of 10 days ago has gone too.
  AuditKeeper later(*storage.audit, AuditOptions{.retention = hours(24 * 365)},
                    [now] { return now + hours(24 * 360); });
  ASSERT_TRUE(later.RemoveExpired().ok());
  EXPECT_EQ(Count(*storage.audit), 1u);
}

TEST(AuditKeeperTest, ZeroRetentionKeepsEveryRecord) {
  testing::TempDir dir;
  const Clock::time_point now = Clock::now();
  storage::Storage storage = ThreeTeaches(dir, now);
  AuditKeeper keeper(*storage.audit, AuditOptions{.retention = hours(0)},
                     [now] { return now + hours(24 * 36'500); });
  absl::StatusOr<int64_t> removed = keeper.RemoveExpired();
  ASSERT_TRUE(removed.ok()) << removed.status();
  EXPECT_EQ(*removed, 0);
  EXPECT_EQ(Count(*storage.audit), 3u);
}

}  // namespace
}  // namespace objmem::server
