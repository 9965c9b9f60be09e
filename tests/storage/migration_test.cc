// objmem-server migrate's copy from SQLite into a real PostgreSQL: every
// instance keeps its id, cloud and provenance, tokens keep working, new ids
// continue past the old ones, and a target that holds a memory is refused.
#include "storage/migration.h"

#include <gtest/gtest.h>

#include <map>

#include "storage/sqlite_memory_store.h"
#include "storage/storage.h"
#include "tests/postgres_server.h"
#include "tests/test_data.h"

namespace objmem::storage {
namespace {

using objmem::testing::TempDir;

TEST(MigrationTest, CopiesAnSqliteMemoryWholeIntoPostgres) {
  OBJMEM_START_POSTGRES(postgres);
  TempDir dir;
  StorageLocation sqlite;
  sqlite.data_dir = dir.path();
  std::vector<Instance> instances(1203);  // more than one batch
  std::vector<PointCloud> clouds(instances.size());
  std::string token;
  {
    absl::StatusOr<Storage> storage = OpenStorage(sqlite);
    ASSERT_TRUE(storage.ok()) << storage.status();
    ASSERT_TRUE(storage->memory->SetConfiguration("descriptor=good").ok());
    std::vector<Insertion> insertions;
    for (size_t i = 0; i < instances.size(); ++i) {
      instances[i].label = "c" + std::to_string(i % 7);
      instances[i].view.shape = {0.5f, static_cast<float>(i), 1e-7f};
      instances[i].view.color = {0.25f, 0.5f, 0.75f};
      instances[i].provenance = {
          "arm-" + std::to_string(i % 3), static_cast<int64_t>(i) * 1000,
          i % 5 ? LearningEvent::kTeach : LearningEvent::kCorrect};
      if (i % 5 == 0) {  // a track's view
        instances[i].provenance.track =
            TrackOrigin{"arm-0", "desk", static_cast<int64_t>(i), 0.1 * i};
      }
      clouds[i].xyz = {0.1f * i, 0.2f, 0.3f};
      clouds[i].rgb = {1, 2, static_cast<uint8_t>(i)};
      insertions.push_back({&instances[i], &clouds[i]});
    }
    absl::StatusOr<Inserted> inserted =
        storage->memory->CommitInserts(insertions);
    ASSERT_TRUE(inserted.ok()) << inserted.status();
    for (size_t i = 0; i < instances.size(); ++i) {
      instances[i].id = inserted->ids[i];
    }
    // The last one deleted: its id must not come back in PostgreSQL.
    ASSERT_TRUE(
        storage->memory->CommitDelete(instances.back().id, LocalOperator())
            .ok());
    token = storage->tokens
                ->Add("arm-1", "teacher", 0, {.max_calls_per_second = 7.5},
                      LocalOperator())
                ->secret;
  }
  const std::string uri = postgres->Uri();
  absl::StatusOr<MigrationSummary> summary =
      MigrateSqliteToPostgres(dir.path(), uri, std::chrono::seconds(5));
  ASSERT_TRUE(summary.ok()) << summary.status();
  EXPECT_EQ(summary->instances, 1202);
  EXPECT_EQ(summary->tokens, 1);
  EXPECT_EQ(summary->configuration, "descriptor=good");

  StorageLocation target;
  target.database = uri;
  absl::StatusOr<Storage> migrated = OpenStorage(target);
  ASSERT_TRUE(migrated.ok());
  EXPECT_EQ(**migrated->memory->Configuration(), "descriptor=good");
  std::map<InstanceId, Instance> loaded;  // a load's order is its own
  ASSERT_TRUE(migrated->memory
                  ->LoadInstances([&](Instance instance) {
                    const InstanceId id = instance.id;
                    EXPECT_TRUE(loaded.emplace(id, std::move(instance)).second);
                    return absl::OkStatus();
                  })
                  .ok());
  ASSERT_EQ(loaded.size(), 1202u);
  for (size_t i = 0; i < loaded.size(); ++i) {
    const auto it = loaded.find(instances[i].id);
    ASSERT_NE(it, loaded.end()) << instances[i].id;
    EXPECT_EQ(it->second.label, instances[i].label);
    EXPECT_EQ(it->second.view.shape, instances[i].view.shape);
    EXPECT_EQ(it->second.provenance.robot_id, instances[i].provenance.robot_id);
    EXPECT_EQ(it->second.provenance.event, instances[i].provenance.event);
  }
  // Where the track's views were seen, as their records say.
  for (size_t i : {size_t{0}, size_t{5}, size_t{6}, size_t{1200}}) {
    absl::StatusOr<InstanceRecord> record =
        migrated->memory->Record(instances[i].id);
    ASSERT_TRUE(record.ok()) << record.status();
    EXPECT_EQ(record->provenance.track, instances[i].provenance.track) << i;
  }
  size_t c = 0;
  ASSERT_TRUE(migrated->memory
                  ->LoadClouds([&](InstanceId id, PointCloud cloud) {
                    EXPECT_EQ(id, instances[c].id);
                    EXPECT_EQ(cloud.xyz, clouds[c].xyz);
                    EXPECT_EQ(cloud.rgb, clouds[c].rgb);
                    ++c;
                    return absl::OkStatus();
                  })
                  .ok());
  absl::StatusOr<Credential> who = migrated->tokens->Authenticate(token);
  ASSERT_TRUE(who.ok()) << who.status();
  EXPECT_EQ(who->robot_id, "arm-1");
  EXPECT_EQ(who->limits, CallLimits{.max_calls_per_second = 7.5});
  Instance next;
  next.label = "new";
  next.view.shape = {1, 2, 3};
  PointCloud cloud{{0, 0, 0}, {}};
  Insertion insertion{&next, &cloud};
  absl::StatusOr<Inserted> inserted =
      migrated->memory->CommitInserts({&insertion, 1});
  ASSERT_TRUE(inserted.ok()) << inserted.status();
  ASSERT_EQ(inserted->ids.size(), 1u);
  EXPECT_GT(inserted->ids[0], instances.back().id);

  // A second migration into the same, now full, database is refused.
  absl::StatusOr<MigrationSummary> again =
      MigrateSqliteToPostgres(dir.path(), uri, std::chrono::seconds(5));
  EXPECT_EQ(again.status().code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_NE(again.status().message().find("empty database"), std::string::npos);
}

// A memory whose every instance was deleted copies as an empty one (an
// import of no instances), and its ids still continue past the deleted.
TEST(MigrationTest, AMemoryWithEveryInstanceDeletedCopies) {
  OBJMEM_START_POSTGRES(postgres);
  TempDir dir;
  InstanceId deleted = 0;
  {
    absl::StatusOr<std::unique_ptr<SqliteMemoryStore>> store =
        SqliteMemoryStore::Open(dir.path());
    ASSERT_TRUE(store.ok()) << store.status();
    Instance gone;
    gone.label = "gone";
    gone.view.shape = {1, 2, 3};
    const PointCloud cloud{{0, 0, 0}, {}};
    const Insertion insertion{&gone, &cloud};
    absl::StatusOr<Inserted> inserted =
        (*store)->CommitInserts({&insertion, 1});
    ASSERT_TRUE(inserted.ok()) << inserted.status();
    deleted = inserted->ids[0];
    ASSERT_TRUE((*store)->CommitDelete(deleted, LocalOperator()).ok());
  }
  const std::string uri = postgres->Uri("emptied");
  absl::StatusOr<MigrationSummary> summary =
      MigrateSqliteToPostgres(dir.path(), uri, std::chrono::seconds(5));
  ASSERT_TRUE(summary.ok()) << summary.status();
  EXPECT_EQ(summary->instances, 0);
  StorageLocation target;
  target.database = uri;
  absl::StatusOr<Storage> migrated = OpenStorage(target);
  ASSERT_TRUE(migrated.ok()) << migrated.status();
  Instance next;
  next.label = "new";
  next.view.shape = {1, 2, 3};
  const PointCloud cloud{{0, 0, 0}, {}};
  const Insertion insertion{&next, &cloud};
  absl::StatusOr<Inserted> inserted =
      migrated->memory->CommitInserts({&insertion, 1});
  ASSERT_TRUE(inserted.ok()) << inserted.status();
  EXPECT_GT(inserted->ids[0], deleted);
}

TEST(MigrationTest, BadSourcesAndTargetsAreClearErrors) {
  TempDir dir;
  absl::StatusOr<MigrationSummary> none = MigrateSqliteToPostgres(
      dir.path(), "postgresql://objmem@127.0.0.1:1/x", std::chrono::seconds(1));
  EXPECT_EQ(none.status().code(), absl::StatusCode::kNotFound);
  ASSERT_TRUE(SqliteMemoryStore::Open(dir.path()).ok());
  absl::StatusOr<MigrationSummary> unreachable = MigrateSqliteToPostgres(
      dir.path(), "postgresql://objmem@127.0.0.1:1/x", std::chrono::seconds(1));
  EXPECT_EQ(unreachable.status().code(), absl::StatusCode::kUnavailable);
  absl::StatusOr<MigrationSummary> unparsed =
      MigrateSqliteToPostgres(dir.path(), "not a uri", std::chrono::seconds(1));
  EXPECT_EQ(unparsed.status().code(), absl::StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace objmem::storage
