// The audit trail on a real database: every change of the memory and its
// tokens is recorded in the change's own transaction, with who asked and
// the version it made; a change whose record cannot be stored is not made;
// the trail is read newest first by robot and time, and aged out in steps.
#include "storage/audit_trail.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "memory/instance.h"
#include "storage/sqlite_database.h"
#include "tests/storage/storage_backends.h"

namespace objmem::storage {
namespace {

using AuditTrailTest = StorageBackendTest;

struct Taught {
  Instance instance;
  PointCloud cloud;
};

Taught MakeView(int seed, const std::string& label, LearningEvent event) {
  Taught t;
  t.instance.label = label;
  t.instance.view.shape = {0.25f * seed, 0.5f, 0.125f};
  t.instance.view.color = {0.1f, 0.2f, 0.3f};
  t.instance.provenance = {"arm", 1'000'000 + seed, event};
  t.cloud.xyz = {0.01f * seed, 0.02f, 0.03f};
  t.cloud.rgb = {1, 2, 3};
  return t;
}

// Commits the views in one transaction, each asked for by `requester`.
absl::StatusOr<Inserted> Commit(MemoryStore& store, std::vector<Taught>& views,
                                const Requester& requester) {
  std::vector<Insertion> insertions;
  for (Taught& t : views) {
    insertions.push_back({&t.instance, &t.cloud, &requester});
  }
  return store.CommitInserts(insertions);
}

std::vector<AuditRecord> All(AuditTrail& trail, AuditQuery query = {}) {
  absl::StatusOr<std::vector<AuditRecord>> records = trail.Find(query);
  EXPECT_TRUE(records.ok()) << records.status();
  return records.ok() ? *records : std::vector<AuditRecord>{};
}

std::vector<AuditAction> Actions(const std::vector<AuditRecord>& records) {
  std::vector<AuditAction> actions;
  for (const AuditRecord& record : records) actions.push_back(record.action);
  return actions;
}

TEST_P(AuditTrailTest, EveryChangeIsRecordedWithWhoAskedAndItsVersion) {
  absl::StatusOr<Storage> opened = OpenStorage(location_, "replica-a");
  ASSERT_TRUE(opened.ok()) << opened.status();
  Storage& storage = *opened;
  ASSERT_NE(storage.audit, nullptr);
  const Requester cam{"cam-1", "0123456789ab"};
  const Requester ops{"ops", "ba9876543210"};

  std::vector<Taught> taught = {MakeView(1, "mug", LearningEvent::kTeach),
                                MakeView(2, "mug", LearningEvent::kTeach),
                                MakeView(3, "cup", LearningEvent::kCorrect)};
  absl::StatusOr<Inserted> inserted = Commit(*storage.memory, taught, cam);
  ASSERT_TRUE(inserted.ok()) << inserted.status();
  absl::StatusOr<Removal> deleted =
      storage.memory->CommitDelete(inserted->ids[0], ops);
  ASSERT_TRUE(deleted.ok()) << deleted.status();
  absl::StatusOr<NewToken> token =
      storage.tokens->Add("cam-2", "teacher", 0, {}, ops);
  ASSERT_TRUE(token.ok()) << token.status();
  absl::StatusOr<Removal> forgot = storage.memory->CommitForget("mug", ops);
  ASSERT_TRUE(forgot.ok()) << forgot.status();
  ASSERT_TRUE(storage.tokens->Revoke("cam-2", ops).ok());
  ASSERT_TRUE(
      storage.memory->UpdateViews({}, "configuration", LocalOperator()).ok());

  const std::vector<AuditRecord> records = All(*storage.audit);
  ASSERT_EQ(records.size(), 8u);
  EXPECT_EQ(
      Actions(records),
      (std::vector<AuditAction>{
          AuditAction::kRedescribe, AuditAction::kRevokeToken,
          AuditAction::kForget, AuditAction::kAddToken, AuditAction::kDelete,
          AuditAction::kCorrect, AuditAction::kTeach, AuditAction::kTeach}));
  for (size_t i = 1; i < records.size(); ++i) {
    EXPECT_LT(records[i].id, records[i - 1].id) << "newest first";
  }
  for (const AuditRecord& record : records) {
    EXPECT_EQ(record.replica_id, "replica-a");
    EXPECT_GT(record.unix_micros, 0);
  }
  // The teaches, one each, at their provenance's time and log positions.
  for (int i = 0; i < 3; ++i) {
    const AuditRecord& record = records[7 - i];
    EXPECT_EQ(record.requester.robot_id, "cam-1");
    EXPECT_EQ(record.requester.token_id, "0123456789ab");
    EXPECT_EQ(record.target, taught[i].instance.label);
    EXPECT_EQ(record.instance_id, inserted->ids[i]);
    EXPECT_EQ(record.count, 1);
    EXPECT_EQ(record.unix_micros, 1'000'000 + i + 1);
    EXPECT_EQ(record.memory_version, inserted->last - 2 + i);
  }
  const AuditRecord& deletion = records[4];
  EXPECT_EQ(deletion.requester.robot_id, "ops");
  EXPECT_EQ(deletion.requester.token_id, "ba9876543210");
  EXPECT_EQ(deletion.target, "mug");
  EXPECT_EQ(deletion.instance_id, inserted->ids[0]);
  EXPECT_EQ(deletion.memory_version, deleted->version);
  const AuditRecord& added = records[3];
  EXPECT_EQ(added.target, "cam-2");
  EXPECT_EQ(added.role, "teacher");
  EXPECT_EQ(added.count, 1);
  // A token change moves no version: the memory's at the time.
  EXPECT_EQ(added.memory_version, deleted->version);
  const AuditRecord& forgetting = records[2];
  EXPECT_EQ(forgetting.target, "mug");
  EXPECT_EQ(forgetting.count, 1);  // the second mug; the first was deleted
  EXPECT_EQ(forgetting.memory_version, forgot->version);
  EXPECT_EQ(records[1].target, "cam-2");
  EXPECT_EQ(records[1].count, 1);
  EXPECT_EQ(records[0].requester.robot_id, "objmem-server");
  EXPECT_EQ(records[0].requester.token_id, "");
  EXPECT_EQ(records[0].memory_version, forgot->version);

  // A change refused (nothing to remove) records nothing.
  EXPECT_EQ(storage.memory->CommitForget("mug", ops).status().code(),
            absl::StatusCode::kNotFound);
  EXPECT_EQ(storage.tokens->Revoke("cam-2", ops).status().code(),
            absl::StatusCode::kNotFound);
  EXPECT_EQ(All(*storage.audit).size(), 8u);
}

TEST_P(AuditTrailTest, FindsByRobotAndTimeAndPagesBack) {
  Storage storage = Open();
  ASSERT_NE(storage.audit, nullptr);
  std::vector<Taught> by_cam = {MakeView(1, "mug", LearningEvent::kTeach),
                                MakeView(2, "mug", LearningEvent::kTeach),
                                MakeView(3, "mug", LearningEvent::kTeach)};
  std::vector<Taught> by_arm = {MakeView(4, "cup", LearningEvent::kTeach)};
  ASSERT_TRUE(Commit(*storage.memory, by_cam, {"cam", ""}).ok());
  ASSERT_TRUE(Commit(*storage.memory, by_arm, {"arm", ""}).ok());

  EXPECT_EQ(All(*storage.audit, {.robot_id = "arm"}).size(), 1u);
  EXPECT_EQ(All(*storage.audit, {.robot_id = "cam"}).size(), 3u);
  EXPECT_EQ(All(*storage.audit, {.robot_id = "nobody"}).size(), 0u);
  // Made at or after: the views' times are 1,000,001 to 1,000,004.
  const std::vector<AuditRecord> late =
      All(*storage.audit, {.since_unix_micros = 1'000'003});
  ASSERT_EQ(late.size(), 2u);
  EXPECT_EQ(late[0].unix_micros, 1'000'004);
  // Pages of two, back from the newest, meet every record once.
  std::vector<int64_t> seen;
  AuditQuery page{.limit = 2};
  while (true) {
    const std::vector<AuditRecord> records = All(*storage.audit, page);
    for (const AuditRecord& record : records) seen.push_back(record.id);
    if (records.size() < 2) break;
    page.before_id = records.back().id;
  }
  ASSERT_EQ(seen.size(), 4u);
  for (size_t i = 1; i < seen.size(); ++i) EXPECT_LT(seen[i], seen[i - 1]);
}

TEST_P(AuditTrailTest, BadQueriesNameTheField) {
  Storage storage = Open();
  ASSERT_NE(storage.audit, nullptr);
  const struct {
    AuditQuery query;
    const char* field;
  } bad[] = {{{.limit = 0}, "limit"},
             {{.limit = kMaxAuditLimit + 1}, "limit"},
             {{.since_unix_micros = -1}, "since_unix_micros"},
             {{.before_id = -5}, "before_id"}};
  for (const auto& [query, field] : bad) {
    absl::StatusOr<std::vector<AuditRecord>> found = storage.audit->Find(query);
    EXPECT_EQ(found.status().code(), absl::StatusCode::kInvalidArgument);
    EXPECT_NE(found.status().message().find(field), std::string::npos)
        << found.status();
  }
}

TEST_P(AuditTrailTest, AChangeWhoseRecordCannotBeStoredIsNotMade) {
  Storage storage = Open();
  ASSERT_NE(storage.audit, nullptr);
  const Requester cam{"cam", ""};
  std::vector<Taught> kept = {MakeView(1, "mug", LearningEvent::kTeach)};
  absl::StatusOr<Inserted> first = Commit(*storage.memory, kept, cam);
  ASSERT_TRUE(first.ok()) << first.status();
  // The audit table refuses every row from now on.
  if (GetParam() == "sqlite") {
    absl::StatusOr<std::unique_ptr<SqliteDatabase>> db =
        SqliteDatabase::Open(dir_.path() + "/data/objmem.db", /*create=*/false);
    ASSERT_TRUE(db.ok()) << db.status();
    ASSERT_TRUE((*db)
                    ->Execute("CREATE TRIGGER refuse BEFORE INSERT ON audit "
                              "BEGIN SELECT RAISE(ABORT, 'audit refused'); "
                              "END")
                    .ok());
  } else {
    postgres_->Psql(
        location_.database.substr(location_.database.rfind('/') + 1),
        "CREATE FUNCTION refuse() RETURNS trigger AS $$ BEGIN RAISE "
        "EXCEPTION 'audit refused'; END $$ LANGUAGE plpgsql; CREATE TRIGGER "
        "refuse BEFORE INSERT ON audit FOR EACH ROW EXECUTE FUNCTION "
        "refuse()");
  }
  std::vector<Taught> refused = {MakeView(2, "cup", LearningEvent::kTeach)};
  EXPECT_FALSE(Commit(*storage.memory, refused, cam).ok());
  EXPECT_FALSE(storage.memory->CommitDelete(first->ids[0], cam).ok());
  EXPECT_FALSE(storage.memory->CommitForget("mug", cam).ok());
  EXPECT_FALSE(storage.tokens->Add("cam", "reader", 0, {}, cam).ok());
  EXPECT_FALSE(storage.memory->UpdateViews({}, "other", cam).ok());

  // Nothing of those changes was made: the one instance, its version, no
  // token, the configuration as it was.
  absl::StatusOr<std::vector<InstanceRecord>> listed =
      storage.memory->List({}, 0, 10);
  ASSERT_TRUE(listed.ok()) << listed.status();
  ASSERT_EQ(listed->size(), 1u);
  EXPECT_EQ((*listed)[0].id, first->ids[0]);
  absl::StatusOr<std::vector<LoggedChange>> log =
      storage.memory->ReadLog({0, 100, true});
  ASSERT_TRUE(log.ok()) << log.status();
  EXPECT_EQ(log->size(), 1u);
  absl::StatusOr<std::vector<TokenRecord>> tokens = storage.tokens->List();
  ASSERT_TRUE(tokens.ok()) << tokens.status();
  EXPECT_TRUE(tokens->empty());
  absl::StatusOr<std::optional<std::string>> configuration =
      storage.memory->Configuration();
  ASSERT_TRUE(configuration.ok()) << configuration.status();
  EXPECT_FALSE(configuration->has_value());
  EXPECT_EQ(All(*storage.audit).size(), 1u);
}

TEST_P(AuditTrailTest, OldRecordsAreRemovedOldestFirstInSteps) {
  Storage storage = Open();
  ASSERT_NE(storage.audit, nullptr);
  std::vector<Taught> taught;
  for (int i = 1; i <= 5; ++i) {
    taught.push_back(MakeView(i, "mug", LearningEvent::kTeach));
  }
  ASSERT_TRUE(Commit(*storage.memory, taught, {"cam", ""}).ok());
  // Made before 1,000,005: four records, removed at most three at a time.
  absl::StatusOr<int64_t> removed = storage.audit->RemoveBefore(1'000'005, 3);
  ASSERT_TRUE(removed.ok()) << removed.status();
  EXPECT_EQ(*removed, 3);
  std::vector<AuditRecord> left = All(*storage.audit);
  ASSERT_EQ(left.size(), 2u);
  EXPECT_EQ(left[1].unix_micros, 1'000'004);
  removed = storage.audit->RemoveBefore(1'000'005, 3);
  ASSERT_TRUE(removed.ok()) << removed.status();
  EXPECT_EQ(*removed, 1);
  left = All(*storage.audit);
  ASSERT_EQ(left.size(), 1u);
  EXPECT_EQ(left[0].unix_micros, 1'000'005);
}

OBJMEM_STORAGE_BACKENDS(AuditTrailTest);

}  // namespace
}  // namespace objmem::storage
