// TokenStore on a real database: tokens authenticate their robot with its
// role until revoked, and the file holds no token.
#include "storage/token_store.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "storage/postgres_token_store.h"
#include "storage/sqlite_token_store.h"
#include "tests/storage/storage_backends.h"
#include "tests/test_data.h"

namespace objmem::storage {
namespace {

using testing::TempDir;

using TokenStoreTest = StorageBackendTest;

TEST_P(TokenStoreTest, TokensAuthenticateUntilRevoked) {
  Storage storage = Open();
  ASSERT_NE(storage.tokens, nullptr);
  TokenStore* tokens = storage.tokens.get();
  absl::StatusOr<std::string> teacher = tokens->Add("arm-1", "teacher");
  absl::StatusOr<std::string> admin = tokens->Add("ops", "admin");
  ASSERT_TRUE(teacher.ok() && admin.ok());
  EXPECT_NE(*teacher, *admin);
  EXPECT_EQ(teacher->rfind("objmem_", 0), 0u);

  absl::StatusOr<Credential> who = tokens->Authenticate(*teacher);
  ASSERT_TRUE(who.ok()) << who.status();
  EXPECT_EQ(who->robot_id, "arm-1");
  EXPECT_EQ(who->role, "teacher");
  EXPECT_EQ(tokens->Authenticate("objmem_guess").status().code(),
            absl::StatusCode::kUnauthenticated);

  absl::StatusOr<int64_t> revoked = tokens->Revoke("arm-1");
  ASSERT_TRUE(revoked.ok());
  EXPECT_EQ(*revoked, 1);
  EXPECT_EQ(tokens->Authenticate(*teacher).status().code(),
            absl::StatusCode::kUnauthenticated);
  EXPECT_TRUE(tokens->Authenticate(*admin).ok());
  EXPECT_EQ(tokens->Revoke("arm-1").status().code(),
            absl::StatusCode::kNotFound);
}

TEST_P(TokenStoreTest, ListNeverShowsTheToken) {
  Storage storage = Open();
  ASSERT_NE(storage.tokens, nullptr);
  TokenStore* tokens = storage.tokens.get();
  absl::StatusOr<std::string> token = tokens->Add("cam", "reader");
  ASSERT_TRUE(token.ok());
  absl::StatusOr<std::vector<TokenRecord>> records = tokens->List();
  ASSERT_TRUE(records.ok());
  ASSERT_EQ(records->size(), 1u);
  EXPECT_EQ((*records)[0].robot_id, "cam");
  EXPECT_EQ((*records)[0].role, "reader");
  EXPECT_EQ((*records)[0].sha256_prefix.size(), 12u);
  EXPECT_EQ(token->find((*records)[0].sha256_prefix), std::string::npos);
  // The database holds the hash only.
  const std::string db =
      GetParam() == "sqlite"
          ? ::objmem::testing::ReadTextFile(dir_.path() + "/data/objmem.db") +
                ::objmem::testing::ReadTextFile(dir_.path() +
                                                "/data/objmem.db-wal")
          : postgres_->Psql(
                location_.database.substr(location_.database.rfind('/') + 1),
                "SELECT * FROM tokens");
  EXPECT_NE(db.find("cam"), std::string::npos);
  EXPECT_EQ(db.find(*token), std::string::npos);
}

TEST_P(TokenStoreTest, ABadRobotIdIsRefused) {
  Storage storage = Open();
  ASSERT_NE(storage.tokens, nullptr);
  TokenStore* tokens = storage.tokens.get();
  for (const char* robot : {"", "has space", "semi;colon"}) {
    absl::StatusOr<std::string> token = tokens->Add(robot, "reader");
    ASSERT_FALSE(token.ok()) << robot;
    EXPECT_EQ(token.status().code(), absl::StatusCode::kInvalidArgument);
  }
  EXPECT_FALSE(tokens->Add(std::string(65, 'r'), "reader").ok());
  EXPECT_TRUE(tokens->Add(std::string(64, 'r'), "reader").ok());
}

TEST_P(TokenStoreTest, AnotherConnectionSeesChanges) {
  Storage server = Open();
  Storage cli = Open();
  ASSERT_NE(server.tokens, nullptr);
  ASSERT_NE(cli.tokens, nullptr);
  absl::StatusOr<std::string> token = cli.tokens->Add("late", "teacher");
  ASSERT_TRUE(token.ok());
  EXPECT_TRUE(server.tokens->Authenticate(*token).ok());
  ASSERT_TRUE(cli.tokens->Revoke("late").ok());
  EXPECT_FALSE(server.tokens->Authenticate(*token).ok());
}

// The token table belongs to the memory's schema: a token store opened on a
// database no memory store has migrated says so, and works once one has.
TEST_P(TokenStoreTest, NeedsTheMemorySchemaFirst) {
  absl::Status early;
  if (GetParam() == "sqlite") {
    std::filesystem::create_directories(location_.data_dir);
    std::ofstream(location_.data_dir + "/objmem.db").close();  // empty SQLite
    early = SqliteTokenStore::Open(location_.data_dir).status();
  } else {
    absl::StatusOr<PostgresAddress> address =
        ParsePostgresUri(location_.database);
    ASSERT_TRUE(address.ok()) << address.status();
    early =
        PostgresTokenStore::Open(*address, std::chrono::seconds(5)).status();
  }
  EXPECT_EQ(early.code(), absl::StatusCode::kFailedPrecondition) << early;
  EXPECT_NE(early.message().find("open its memory store first"),
            std::string::npos)
      << early;
  Storage storage = Open();
  ASSERT_NE(storage.tokens, nullptr);
  EXPECT_TRUE(storage.tokens->Add("arm-1", "teacher").ok());
}

OBJMEM_STORAGE_BACKENDS(TokenStoreTest);

}  // namespace
}  // namespace objmem::storage
