// SqliteDatabase, SqliteStatement and SqliteTransaction on real files: every
// error comes back as a status, none is dropped.
#include "storage/sqlite_database.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "tests/test_data.h"

namespace objmem::storage {
namespace {

using testing::TempDir;

std::unique_ptr<SqliteDatabase> OpenWithTable(const std::string& path) {
  absl::StatusOr<std::unique_ptr<SqliteDatabase>> db =
      SqliteDatabase::Open(path, /*create=*/true);
  EXPECT_TRUE(db.ok()) << db.status();
  EXPECT_TRUE(
      (*db)->Execute("CREATE TABLE t(k INTEGER PRIMARY KEY, v TEXT)").ok());
  return *std::move(db);
}

int64_t Count(SqliteDatabase& db) {
  absl::StatusOr<SqliteStatement> count =
      SqliteStatement::Prepare(db, "SELECT COUNT(*) FROM t");
  EXPECT_TRUE(count.ok());
  EXPECT_TRUE(*count->Step());
  return count->ColumnInt(0);
}

TEST(SqliteDatabaseTest, MissingFileIsAnErrorUnlessCreated) {
  TempDir dir;
  absl::StatusOr<std::unique_ptr<SqliteDatabase>> missing =
      SqliteDatabase::Open(dir.path() + "/absent.db", /*create=*/false);
  EXPECT_FALSE(missing.ok());
  EXPECT_TRUE(
      SqliteDatabase::Open(dir.path() + "/new.db", /*create=*/true).ok());
}

TEST(SqliteDatabaseTest, BadSqlNamesTheStatement) {
  TempDir dir;
  std::unique_ptr<SqliteDatabase> db = OpenWithTable(dir.path() + "/a.db");
  absl::Status executed = db->Execute("SELEKT 1");
  EXPECT_EQ(executed.code(), absl::StatusCode::kInternal);
  absl::StatusOr<SqliteStatement> prepared =
      SqliteStatement::Prepare(*db, "SELECT nope FROM t");
  ASSERT_FALSE(prepared.ok());
  EXPECT_NE(prepared.status().message().find("SELECT nope FROM t"),
            std::string::npos)
      << prepared.status();
}

TEST(SqliteDatabaseTest, AFailedBindIsReportedByStep) {
  TempDir dir;
  std::unique_ptr<SqliteDatabase> db = OpenWithTable(dir.path() + "/a.db");
  absl::StatusOr<SqliteStatement> insert =
      SqliteStatement::Prepare(*db, "INSERT INTO t(k, v) VALUES(?1, ?2)");
  ASSERT_TRUE(insert.ok());
  insert->BindInt(1, 7);
  insert->BindText(3, "no such parameter");  // out of range
  insert->BindText(2, "seven");
  absl::Status run = insert->Run();
  EXPECT_FALSE(run.ok());
  EXPECT_NE(run.message().find("binding parameter 3"), std::string::npos)
      << run;
  EXPECT_EQ(Count(*db), 0) << "a statement with a failed bind must not run";
  // Reset clears the kept error: the statement is usable again.
  insert->BindInt(1, 7);
  insert->BindText(2, "seven");
  EXPECT_TRUE(insert->Run().ok());
  EXPECT_EQ(Count(*db), 1);
  EXPECT_EQ(db->Changes(), 1);
}

TEST(SqliteDatabaseTest, ConstraintViolationIsAnError) {
  TempDir dir;
  std::unique_ptr<SqliteDatabase> db = OpenWithTable(dir.path() + "/a.db");
  ASSERT_TRUE(db->Execute("INSERT INTO t VALUES(1, 'a')").ok());
  absl::StatusOr<SqliteStatement> insert =
      SqliteStatement::Prepare(*db, "INSERT INTO t(k, v) VALUES(?1, ?2)");
  ASSERT_TRUE(insert.ok());
  insert->BindInt(1, 1);
  insert->BindText(2, "again");
  EXPECT_FALSE(insert->Run().ok());
}

TEST(SqliteDatabaseTest, TransactionRollsBackUnlessCommitted) {
  TempDir dir;
  std::unique_ptr<SqliteDatabase> db = OpenWithTable(dir.path() + "/a.db");
  {
    absl::StatusOr<SqliteTransaction> transaction =
        SqliteTransaction::Begin(*db);
    ASSERT_TRUE(transaction.ok());
    ASSERT_TRUE(db->Execute("INSERT INTO t VALUES(1, 'a')").ok());
  }  // destroyed uncommitted
  EXPECT_EQ(Count(*db), 0);
  {
    absl::StatusOr<SqliteTransaction> transaction =
        SqliteTransaction::Begin(*db);
    ASSERT_TRUE(transaction.ok());
    ASSERT_TRUE(db->Execute("INSERT INTO t VALUES(1, 'a')").ok());
    ASSERT_TRUE(transaction->Commit().ok());
  }
  EXPECT_EQ(Count(*db), 1);
}

// An attached file is created when absent, and one transaction writes
// both files; a file that is no database is refused, by name.
TEST(SqliteDatabaseTest, AnAttachedFileIsCreatedAndWrittenWithTheMain) {
  TempDir dir;
  std::unique_ptr<SqliteDatabase> db = OpenWithTable(dir.path() + "/a.db");
  ASSERT_TRUE(db->Attach(dir.path() + "/b.db", "other").ok());
  EXPECT_TRUE(std::filesystem::exists(dir.path() + "/b.db"));
  ASSERT_TRUE(db->Execute("CREATE TABLE other.t(k INTEGER PRIMARY KEY)").ok());
  {
    absl::StatusOr<SqliteTransaction> transaction =
        SqliteTransaction::Begin(*db);
    ASSERT_TRUE(transaction.ok());
    ASSERT_TRUE(db->Execute("INSERT INTO main.t VALUES(1, 'a');"
                            "INSERT INTO other.t VALUES(7)")
                    .ok());
    ASSERT_TRUE(transaction->Commit().ok());
  }
  EXPECT_EQ(Count(*db), 1);
  absl::StatusOr<std::unique_ptr<SqliteDatabase>> other =
      SqliteDatabase::Open(dir.path() + "/b.db", /*create=*/false);
  ASSERT_TRUE(other.ok()) << other.status();
  EXPECT_EQ(Count(**other), 1);

  std::ofstream(dir.path() + "/junk.db") << std::string(8192, 'x');
  absl::Status junk = db->Attach(dir.path() + "/junk.db", "junk");
  EXPECT_EQ(junk.code(), absl::StatusCode::kFailedPrecondition) << junk;
  EXPECT_NE(junk.message().find("junk.db"), std::string::npos) << junk;
  EXPECT_NE(junk.message().find("corrupt"), std::string::npos) << junk;
}

}  // namespace
}  // namespace objmem::storage
