// MemoryStore on real SQLite files: what is committed comes back whole after
// a reopen, listings filter and page, and ids are never reused.
#include "storage/memory_store.h"

#include <gtest/gtest.h>

#include "absl/strings/str_cat.h"
#include "tests/test_data.h"

namespace objmem::storage {
namespace {

using testing::TempDir;

struct Taught {
  Instance instance;
  PointCloud cloud;
};

Taught MakeInstance(InstanceId id, const std::string& label,
                    const std::string& robot, int points) {
  Taught t;
  t.instance.id = id;
  t.instance.label = label;
  t.instance.view.shape = {0.25f * id, 0.5f, 0.125f};
  t.instance.view.color = {0.1f, 0.2f, 0.3f * id};
  t.instance.provenance = {robot, 1'000'000 + id, LearningEvent::kTeach};
  for (int i = 0; i < points; ++i) {
    t.cloud.xyz.insert(t.cloud.xyz.end(), {0.01f * i, 0.02f, -0.03f * id});
    t.cloud.rgb.insert(t.cloud.rgb.end(), {10, 20, static_cast<uint8_t>(i)});
  }
  return t;
}

absl::Status Insert(MemoryStore& store, std::vector<Taught>& taught) {
  std::vector<MemoryChange> changes;
  for (Taught& t : taught) {
    MemoryChange change;
    change.kind = MemoryChange::Kind::kInsert;
    change.instance = &t.instance;
    change.cloud = &t.cloud;
    changes.push_back(change);
  }
  return store.Commit(changes);
}

TEST(MemoryStoreTest, ANewStoreHasNoConfigurationAndStartsAtOne) {
  TempDir dir;
  absl::StatusOr<std::unique_ptr<MemoryStore>> store =
      MemoryStore::Open(dir.path() + "/data");
  ASSERT_TRUE(store.ok()) << store.status();
  absl::StatusOr<std::optional<std::string>> configuration =
      (*store)->Configuration();
  ASSERT_TRUE(configuration.ok());
  EXPECT_FALSE(configuration->has_value());
  EXPECT_EQ(*(*store)->NextInstanceId(), 1);
  ASSERT_TRUE((*store)->SetConfiguration("descriptor=good bins=5").ok());
  EXPECT_EQ(**(*store)->Configuration(), "descriptor=good bins=5");
}

TEST(MemoryStoreTest, CommittedInstancesComeBackWholeAfterReopen) {
  TempDir dir;
  std::vector<Taught> taught = {MakeInstance(1, "cup", "arm-1", 12),
                                MakeInstance(2, "plate", "arm-2", 30),
                                MakeInstance(5, "cup", "arm-2", 0)};
  {
    absl::StatusOr<std::unique_ptr<MemoryStore>> store =
        MemoryStore::Open(dir.path());
    ASSERT_TRUE(store.ok());
    ASSERT_TRUE(Insert(**store, taught).ok());
    EXPECT_EQ(*(*store)->NextInstanceId(), 6);
  }
  absl::StatusOr<std::unique_ptr<MemoryStore>> store =
      MemoryStore::Open(dir.path());
  ASSERT_TRUE(store.ok());
  std::vector<Instance> loaded;
  ASSERT_TRUE((*store)
                  ->LoadInstances([&](Instance instance) {
                    loaded.push_back(std::move(instance));
                    return absl::OkStatus();
                  })
                  .ok());
  ASSERT_EQ(loaded.size(), taught.size());
  for (size_t i = 0; i < loaded.size(); ++i) {
    const Instance& want = taught[i].instance;
    EXPECT_EQ(loaded[i].id, want.id);
    EXPECT_EQ(loaded[i].label, want.label);
    EXPECT_EQ(loaded[i].view.shape, want.view.shape);  // bit for bit
    EXPECT_EQ(loaded[i].view.color, want.view.color);
    EXPECT_EQ(loaded[i].provenance.robot_id, want.provenance.robot_id);
    EXPECT_EQ(loaded[i].provenance.unix_micros, want.provenance.unix_micros);
  }
  std::vector<PointCloud> clouds;
  ASSERT_TRUE((*store)
                  ->LoadClouds([&](InstanceId, PointCloud cloud) {
                    clouds.push_back(std::move(cloud));
                    return absl::OkStatus();
                  })
                  .ok());
  ASSERT_EQ(clouds.size(), 3u);
  EXPECT_EQ(clouds[1].xyz, taught[1].cloud.xyz);
  EXPECT_EQ(clouds[1].rgb, taught[1].cloud.rgb);
  EXPECT_EQ(*(*store)->PointCount(2), 30);
  EXPECT_EQ((*store)->PointCount(3).status().code(),
            absl::StatusCode::kNotFound);
  // A visitor's error stops the load and comes back.
  EXPECT_EQ(
      (*store)
          ->LoadInstances([](Instance) { return absl::DataLossError("stop"); })
          .code(),
      absl::StatusCode::kDataLoss);
}

TEST(MemoryStoreTest, ListFiltersAndPages) {
  TempDir dir;
  absl::StatusOr<std::unique_ptr<MemoryStore>> store =
      MemoryStore::Open(dir.path());
  ASSERT_TRUE(store.ok());
  std::vector<Taught> taught;
  for (int id = 1; id <= 7; ++id) {
    taught.push_back(MakeInstance(id, id % 2 ? "cup" : "fork",
                                  id <= 3 ? "arm-1" : "arm-2", id));
  }
  ASSERT_TRUE(Insert(**store, taught).ok());
  absl::StatusOr<std::vector<InstanceRecord>> cups =
      (*store)->List({"cup", ""}, 0, 100);
  ASSERT_TRUE(cups.ok());
  ASSERT_EQ(cups->size(), 4u);  // 1 3 5 7
  EXPECT_EQ((*cups)[3].id, 7);
  EXPECT_EQ((*cups)[3].point_count, 7);
  absl::StatusOr<std::vector<InstanceRecord>> page =
      (*store)->List({"", "arm-2"}, 4, 2);
  ASSERT_TRUE(page.ok());
  ASSERT_EQ(page->size(), 2u);
  EXPECT_EQ((*page)[0].id, 5);
  EXPECT_EQ((*page)[1].id, 6);
  EXPECT_EQ((*page)[0].provenance.robot_id, "arm-2");
}

TEST(MemoryStoreTest, IdsOfDeletedInstancesAreNotReused) {
  TempDir dir;
  {
    absl::StatusOr<std::unique_ptr<MemoryStore>> store =
        MemoryStore::Open(dir.path());
    ASSERT_TRUE(store.ok());
    std::vector<Taught> taught = {MakeInstance(1, "cup", "a", 3),
                                  MakeInstance(2, "cup", "a", 3)};
    ASSERT_TRUE(Insert(**store, taught).ok());
    MemoryChange remove;
    remove.kind = MemoryChange::Kind::kDelete;
    remove.id = 2;
    ASSERT_TRUE((*store)->Commit({&remove, 1}).ok());
  }
  absl::StatusOr<std::unique_ptr<MemoryStore>> store =
      MemoryStore::Open(dir.path());
  ASSERT_TRUE(store.ok());
  EXPECT_EQ(*(*store)->NextInstanceId(), 3);
  EXPECT_EQ((*store)->PointCount(2).status().code(),
            absl::StatusCode::kNotFound);
  MemoryChange forget;
  forget.kind = MemoryChange::Kind::kForget;
  forget.label = "cup";
  ASSERT_TRUE((*store)->Commit({&forget, 1}).ok());
  EXPECT_TRUE((*store)->List({}, 0, 10)->empty());
  EXPECT_EQ(*(*store)->NextInstanceId(), 3);
}

TEST(MemoryStoreTest, ACommitIsAllOrNothing) {
  TempDir dir;
  absl::StatusOr<std::unique_ptr<MemoryStore>> store =
      MemoryStore::Open(dir.path());
  ASSERT_TRUE(store.ok());
  std::vector<Taught> first = {MakeInstance(1, "cup", "a", 3)};
  ASSERT_TRUE(Insert(**store, first).ok());
  // The second change reuses id 1: the whole commit fails, and the fresh
  // id 2 before it is not kept either.
  std::vector<Taught> clash = {MakeInstance(2, "cup", "a", 3),
                               MakeInstance(1, "plate", "a", 3)};
  EXPECT_FALSE(Insert(**store, clash).ok());
  absl::StatusOr<std::vector<InstanceRecord>> all = (*store)->List({}, 0, 10);
  ASSERT_TRUE(all.ok());
  ASSERT_EQ(all->size(), 1u);
  EXPECT_EQ((*all)[0].label, "cup");
}

TEST(MemoryStoreTest, BackupRefusesBadDestinations) {
  TempDir dir;
  absl::StatusOr<std::unique_ptr<MemoryStore>> store =
      MemoryStore::Open(dir.path());
  ASSERT_TRUE(store.ok());
  EXPECT_EQ((*store)->Backup("relative.db").status().code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(
      (*store)->Backup(dir.path() + "/no/such/folder/x.db").status().code(),
      absl::StatusCode::kNotFound);
  EXPECT_EQ((*store)->Backup((*store)->path()).status().code(),
            absl::StatusCode::kInvalidArgument);
  std::vector<Taught> taught = {MakeInstance(1, "cup", "a", 3)};
  ASSERT_TRUE(Insert(**store, taught).ok());
  absl::StatusOr<MemoryStore::BackupSummary> backup =
      (*store)->Backup(dir.path() + "/copy.db");
  ASSERT_TRUE(backup.ok()) << backup.status();
  EXPECT_EQ(backup->instance_count, 1);
  EXPECT_GT(backup->bytes, 0);
  EXPECT_EQ((*store)->Backup(dir.path() + "/copy.db").status().code(),
            absl::StatusCode::kAlreadyExists);
}

}  // namespace
}  // namespace objmem::storage
