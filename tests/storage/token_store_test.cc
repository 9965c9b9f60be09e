// TokenStore on a real database: tokens authenticate their robot with its
// role until revoked, and the file holds no token.
#include "storage/token_store.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <thread>
#include <vector>

#include "memory/instance.h"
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
  EXPECT_EQ(*tokens->Count(), 0u);
  absl::StatusOr<NewToken> made_teacher =
      tokens->Add("arm-1", "teacher", 0, {}, LocalOperator());
  absl::StatusOr<NewToken> made_admin =
      tokens->Add("ops", "admin", 0, {}, LocalOperator());
  ASSERT_TRUE(made_teacher.ok() && made_admin.ok());
  const std::string* teacher = &made_teacher->secret;
  const std::string* admin = &made_admin->secret;
  EXPECT_NE(*teacher, *admin);
  EXPECT_EQ(teacher->rfind("objmem_", 0), 0u);
  EXPECT_EQ(made_teacher->record.robot_id, "arm-1");
  EXPECT_EQ(made_teacher->record.role, "teacher");
  EXPECT_EQ(made_teacher->record.sha256_prefix.size(), 12u);
  EXPECT_EQ(*tokens->Count(), 2u);

  absl::StatusOr<Credential> who = tokens->Authenticate(*teacher);
  ASSERT_TRUE(who.ok()) << who.status();
  EXPECT_EQ(who->robot_id, "arm-1");
  EXPECT_EQ(who->role, "teacher");
  EXPECT_EQ(tokens->Authenticate("objmem_guess").status().code(),
            absl::StatusCode::kUnauthenticated);

  absl::StatusOr<int64_t> revoked = tokens->Revoke("arm-1", LocalOperator());
  ASSERT_TRUE(revoked.ok());
  EXPECT_EQ(*revoked, 1);
  EXPECT_EQ(tokens->Authenticate(*teacher).status().code(),
            absl::StatusCode::kUnauthenticated);
  EXPECT_TRUE(tokens->Authenticate(*admin).ok());
  EXPECT_EQ(tokens->Revoke("arm-1", LocalOperator()).status().code(),
            absl::StatusCode::kNotFound);
  EXPECT_EQ(*tokens->Count(), 1u);
}

TEST_P(TokenStoreTest, ListNeverShowsTheToken) {
  Storage storage = Open();
  ASSERT_NE(storage.tokens, nullptr);
  TokenStore* tokens = storage.tokens.get();
  absl::StatusOr<NewToken> made =
      tokens->Add("cam", "reader", 0, {}, LocalOperator());
  ASSERT_TRUE(made.ok());
  const std::string* token = &made->secret;
  absl::StatusOr<std::vector<TokenRecord>> records = tokens->List();
  ASSERT_TRUE(records.ok());
  ASSERT_EQ(records->size(), 1u);
  EXPECT_EQ((*records)[0].robot_id, "cam");
  EXPECT_EQ((*records)[0].role, "reader");
  EXPECT_EQ((*records)[0].sha256_prefix.size(), 12u);
  EXPECT_EQ((*records)[0].sha256_prefix, made->record.sha256_prefix);
  EXPECT_EQ((*records)[0].last_used_unix_micros, 0);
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
    absl::StatusOr<NewToken> token =
        tokens->Add(robot, "reader", 0, {}, LocalOperator());
    ASSERT_FALSE(token.ok()) << robot;
    EXPECT_EQ(token.status().code(), absl::StatusCode::kInvalidArgument);
  }
  EXPECT_FALSE(
      tokens->Add(std::string(65, 'r'), "reader", 0, {}, LocalOperator()).ok());
  EXPECT_TRUE(
      tokens->Add(std::string(64, 'r'), "reader", 0, {}, LocalOperator()).ok());
}

// A change made through another connection (another process, another
// replica) counts within TokenStore::kRefresh: a new token at once (after
// kMissRefresh at most), a revoked one within the refresh.
TEST_P(TokenStoreTest, AnotherConnectionSeesChanges) {
  Storage server = Open();
  Storage cli = Open();
  ASSERT_NE(server.tokens, nullptr);
  ASSERT_NE(cli.tokens, nullptr);
  EXPECT_EQ(*server.tokens->Count(), 0u);
  absl::StatusOr<NewToken> token =
      cli.tokens->Add("late", "teacher", 0, {}, LocalOperator());
  ASSERT_TRUE(token.ok());
  std::this_thread::sleep_for(TokenStore::kMissRefresh);
  EXPECT_TRUE(server.tokens->Authenticate(token->secret).ok());
  ASSERT_TRUE(cli.tokens->Revoke("late", LocalOperator()).ok());
  const auto revoked = std::chrono::steady_clock::now();
  while (server.tokens->Authenticate(token->secret).ok()) {
    ASSERT_LT(std::chrono::steady_clock::now() - revoked,
              TokenStore::kRefresh + std::chrono::milliseconds(250));
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  EXPECT_EQ(server.tokens->Authenticate(token->secret).status().code(),
            absl::StatusCode::kUnauthenticated);
  EXPECT_EQ(*server.tokens->Count(), 0u);
}

// The store's threading contract (storage/token_store.h): robots
// authenticate from many threads while an admin adds and revokes through the
// same store; a standing token is never refused, and a token revoked through
// this store is refused once Revoke returns (deploy/sanitize.sh tsan runs
// this under ThreadSanitizer).
TEST_P(TokenStoreTest, CallsFromManyThreadsSeeEachChangeWhole) {
  Storage storage = Open();
  ASSERT_NE(storage.tokens, nullptr);
  TokenStore* tokens = storage.tokens.get();
  absl::StatusOr<NewToken> standing =
      tokens->Add("arm-1", "teacher", 0, {}, LocalOperator());
  ASSERT_TRUE(standing.ok()) << standing.status();
  std::atomic<bool> done{false};
  std::atomic<int> refused{0};
  std::atomic<int64_t> calls{0};
  std::vector<std::thread> robots;
  for (int t = 0; t < 4; ++t) {
    robots.emplace_back([&] {
      while (!done) {
        if (!tokens->Authenticate(standing->secret).ok()) ++refused;
        if (!tokens->Count().ok()) ++refused;
        ++calls;
      }
    });
  }
  for (int round = 0; round < 20; ++round) {
    absl::StatusOr<NewToken> made =
        tokens->Add("cam", "reader", 0, {}, LocalOperator());
    ASSERT_TRUE(made.ok()) << made.status();
    EXPECT_TRUE(tokens->Authenticate(made->secret).ok()) << round;
    ASSERT_TRUE(tokens->Revoke("cam", LocalOperator()).ok());
    EXPECT_EQ(tokens->Authenticate(made->secret).status().code(),
              absl::StatusCode::kUnauthenticated)
        << round;
  }
  done = true;
  for (std::thread& robot : robots) robot.join();
  EXPECT_EQ(refused.load(), 0);
  EXPECT_GT(calls.load(), 0);
  EXPECT_EQ(*tokens->Count(), 1u);
}

// An expiring token works until its time and is then refused with the
// reason; an expiry already past is refused when the token is made.
TEST_P(TokenStoreTest, AnExpiredTokenIsRefusedSayingSo) {
  Storage storage = Open();
  ASSERT_NE(storage.tokens, nullptr);
  TokenStore* tokens = storage.tokens.get();
  EXPECT_EQ(tokens->Add("cam", "reader", UnixMicros() - 1, {}, LocalOperator())
                .status()
                .code(),
            absl::StatusCode::kInvalidArgument);
  const int64_t expires = UnixMicros() + 300'000;
  absl::StatusOr<NewToken> made =
      tokens->Add("cam", "reader", expires, {}, LocalOperator());
  ASSERT_TRUE(made.ok()) << made.status();
  EXPECT_EQ(made->record.expires_unix_micros, expires);
  EXPECT_TRUE(tokens->Authenticate(made->secret).ok());
  std::this_thread::sleep_for(std::chrono::microseconds(
      std::max<int64_t>(0, expires - UnixMicros() + 10'000)));
  absl::StatusOr<Credential> expired = tokens->Authenticate(made->secret);
  EXPECT_EQ(expired.status().code(), absl::StatusCode::kUnauthenticated);
  EXPECT_NE(expired.status().message().find("of robot cam expired at"),
            std::string::npos)
      << expired.status();
  EXPECT_EQ(expired.status().message().find(made->secret.substr(7)),
            std::string::npos);
  // Another connection reads the expiry from the database.
  Storage other = Open();
  absl::StatusOr<std::vector<TokenRecord>> listed = other.tokens->List();
  ASSERT_TRUE(listed.ok()) << listed.status();
  ASSERT_EQ(listed->size(), 1u);
  EXPECT_EQ((*listed)[0].expires_unix_micros, expires);
  EXPECT_EQ(other.tokens->Authenticate(made->secret).status().code(),
            absl::StatusCode::kUnauthenticated);
}

// A token's own limits are stored with it: listed, and read by another
// connection with its credential; the rate to a thousandth, a positive one
// never rounded to "no limit"; a negative limit refused.
TEST_P(TokenStoreTest, ATokensLimitsAreStoredWithIt) {
  Storage storage = Open();
  ASSERT_NE(storage.tokens, nullptr);
  TokenStore* tokens = storage.tokens.get();
  const CallLimits limits{.max_calls_in_flight = 3,
                          .max_calls_per_second = 2.5};
  absl::StatusOr<NewToken> cam =
      tokens->Add("cam", "reader", 0, limits, LocalOperator());
  ASSERT_TRUE(cam.ok()) << cam.status();
  EXPECT_EQ(cam->record.limits, limits);
  absl::StatusOr<NewToken> arm = tokens->Add(
      "arm", "teacher", 0, {.max_calls_per_second = 0.0001}, LocalOperator());
  ASSERT_TRUE(arm.ok()) << arm.status();
  const CallLimits slowest{.max_calls_per_second = 0.001};
  EXPECT_EQ(arm->record.limits, slowest);
  absl::StatusOr<NewToken> ops =
      tokens->Add("ops", "admin", 0, {}, LocalOperator());
  ASSERT_TRUE(ops.ok()) << ops.status();
  for (const CallLimits& bad : {CallLimits{.max_calls_in_flight = -1},
                                CallLimits{.max_calls_per_second = -0.5}}) {
    absl::StatusOr<NewToken> refused =
        tokens->Add("bad", "reader", 0, bad, LocalOperator());
    EXPECT_EQ(refused.status().code(), absl::StatusCode::kInvalidArgument);
    EXPECT_NE(refused.status().message().find("max_calls_"), std::string::npos)
        << refused.status();
  }

  Storage other = Open();
  absl::StatusOr<std::vector<TokenRecord>> listed = other.tokens->List();
  ASSERT_TRUE(listed.ok()) << listed.status();
  ASSERT_EQ(listed->size(), 3u);  // by robot: arm, cam, ops
  EXPECT_EQ((*listed)[0].limits, slowest);
  EXPECT_EQ((*listed)[1].limits, limits);
  EXPECT_EQ((*listed)[2].limits, CallLimits{});
  absl::StatusOr<Credential> read = other.tokens->Authenticate(cam->secret);
  ASSERT_TRUE(read.ok()) << read.status();
  EXPECT_EQ(read->limits, limits);
  EXPECT_EQ(other.tokens->Authenticate(ops->secret)->limits, CallLimits{});
}

// A memory made before tokens had limits (SQLite schema 9, PostgreSQL 6)
// is upgraded: its tokens keep working with the server's limits.
TEST_P(TokenStoreTest, ATokenFromBeforeLimitsHasTheServers) {
  std::string secret;
  {
    Storage storage = Open();
    ASSERT_NE(storage.tokens, nullptr);
    secret =
        storage.tokens->Add("cam", "reader", 0, {}, LocalOperator())->secret;
  }
  ExecuteOnClosedStore(
      "ALTER TABLE tokens DROP COLUMN max_calls_in_flight;"
      "ALTER TABLE tokens DROP COLUMN max_millicalls_per_second;"
      "ALTER TABLE instances DROP COLUMN track_robot_id;"
      "ALTER TABLE instances DROP COLUMN track_session;"
      "ALTER TABLE instances DROP COLUMN track_id;"
      "ALTER TABLE instances DROP COLUMN track_stamp;"
      "PRAGMA user_version = 9;",
      "ALTER TABLE tokens DROP COLUMN max_calls_in_flight,"
      " DROP COLUMN max_millicalls_per_second;"
      "ALTER TABLE instances DROP COLUMN track_robot_id, DROP COLUMN "
      "track_session,"
      " DROP COLUMN track_id, DROP COLUMN track_stamp;"
      "UPDATE meta SET value = '6' WHERE key = 'schema_version';");
  Storage upgraded = Open();
  ASSERT_NE(upgraded.tokens, nullptr);
  absl::StatusOr<Credential> cam = upgraded.tokens->Authenticate(secret);
  ASSERT_TRUE(cam.ok()) << cam.status();
  EXPECT_EQ(cam->limits, CallLimits{});
  EXPECT_TRUE(
      upgraded.tokens
          ->Add("arm", "reader", 0, {.max_calls_in_flight = 1}, LocalOperator())
          .ok());
}

// A token's use reaches the database at its first call, and another
// connection lists it; later uses within kLastUsedStep stay in RAM (the
// store that saw them lists them).
TEST_P(TokenStoreTest, ALastUseIsListedEverywhere) {
  Storage server = Open();
  Storage cli = Open();
  ASSERT_NE(server.tokens, nullptr);
  absl::StatusOr<NewToken> token =
      cli.tokens->Add("cam", "reader", 0, {}, LocalOperator());
  ASSERT_TRUE(token.ok());
  const int64_t before = UnixMicros();
  std::this_thread::sleep_for(TokenStore::kMissRefresh);
  ASSERT_TRUE(server.tokens->Authenticate(token->secret).ok());
  absl::StatusOr<std::vector<TokenRecord>> listed = cli.tokens->List();
  ASSERT_TRUE(listed.ok()) << listed.status();
  ASSERT_EQ(listed->size(), 1u);
  const int64_t first_use = (*listed)[0].last_used_unix_micros;
  EXPECT_GE(first_use, before);
  EXPECT_LE(first_use, UnixMicros());
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  ASSERT_TRUE(server.tokens->Authenticate(token->secret).ok());
  EXPECT_EQ((*cli.tokens->List())[0].last_used_unix_micros, first_use);
  EXPECT_GT((*server.tokens->List())[0].last_used_unix_micros, first_use);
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
  EXPECT_TRUE(
      storage.tokens->Add("arm-1", "teacher", 0, {}, LocalOperator()).ok());
}

OBJMEM_STORAGE_BACKENDS(TokenStoreTest);

}  // namespace
}  // namespace objmem::storage
