// TokenStore on a real database: tokens authenticate their robot with its
// role until revoked, and the file holds no token.
#include "storage/token_store.h"

#include <gtest/gtest.h>

#include "storage/memory_store.h"
#include "tests/test_data.h"

namespace objmem::storage {
namespace {

using testing::TempDir;

std::unique_ptr<TokenStore> OpenTokens(const std::string& dir) {
  // MemoryStore::Open creates and migrates the database.
  absl::StatusOr<std::unique_ptr<MemoryStore>> store = MemoryStore::Open(dir);
  EXPECT_TRUE(store.ok()) << store.status();
  absl::StatusOr<std::unique_ptr<TokenStore>> tokens = TokenStore::Open(dir);
  EXPECT_TRUE(tokens.ok()) << tokens.status();
  return *std::move(tokens);
}

TEST(TokenStoreTest, TokensAuthenticateUntilRevoked) {
  TempDir dir;
  std::unique_ptr<TokenStore> tokens = OpenTokens(dir.path());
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

TEST(TokenStoreTest, ListNeverShowsTheToken) {
  TempDir dir;
  std::unique_ptr<TokenStore> tokens = OpenTokens(dir.path());
  absl::StatusOr<std::string> token = tokens->Add("cam", "reader");
  ASSERT_TRUE(token.ok());
  absl::StatusOr<std::vector<TokenRecord>> records = tokens->List();
  ASSERT_TRUE(records.ok());
  ASSERT_EQ(records->size(), 1u);
  EXPECT_EQ((*records)[0].robot_id, "cam");
  EXPECT_EQ((*records)[0].role, "reader");
  EXPECT_EQ((*records)[0].sha256_prefix.size(), 12u);
  EXPECT_EQ(token->find((*records)[0].sha256_prefix), std::string::npos);
  // The database file holds the hash only.
  const std::string db =
      ::objmem::testing::ReadTextFile(dir.path() + "/objmem.db");
  EXPECT_EQ(db.find(*token), std::string::npos);
}

TEST(TokenStoreTest, ABadRobotIdIsRefused) {
  TempDir dir;
  std::unique_ptr<TokenStore> tokens = OpenTokens(dir.path());
  for (const char* robot : {"", "has space", "semi;colon"}) {
    absl::StatusOr<std::string> token = tokens->Add(robot, "reader");
    ASSERT_FALSE(token.ok()) << robot;
    EXPECT_EQ(token.status().code(), absl::StatusCode::kInvalidArgument);
  }
  EXPECT_FALSE(tokens->Add(std::string(65, 'r'), "reader").ok());
  EXPECT_TRUE(tokens->Add(std::string(64, 'r'), "reader").ok());
}

TEST(TokenStoreTest, AnotherConnectionSeesChanges) {
  TempDir dir;
  std::unique_ptr<TokenStore> server = OpenTokens(dir.path());
  absl::StatusOr<std::unique_ptr<TokenStore>> cli =
      TokenStore::Open(dir.path());
  ASSERT_TRUE(cli.ok());
  absl::StatusOr<std::string> token = (*cli)->Add("late", "teacher");
  ASSERT_TRUE(token.ok());
  EXPECT_TRUE(server->Authenticate(*token).ok());
  ASSERT_TRUE((*cli)->Revoke("late").ok());
  EXPECT_FALSE(server->Authenticate(*token).ok());
}

}  // namespace
}  // namespace objmem::storage
