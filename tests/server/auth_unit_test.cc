// Authenticator: who a call speaks for, and what it may do, from its
// metadata alone; tokens from a real token store.
#include <gtest/gtest.h>

#include <map>
#include <string>

#include "objmem/v1/perceptual_memory.grpc.pb.h"
#include "server/auth.h"
#include "storage/storage.h"
#include "tests/test_data.h"

namespace objmem::server {
namespace {

using Metadata = Authenticator::Metadata;

// The token store of a new memory in `dir`.
std::unique_ptr<storage::TokenStore> OpenTokens(const testing::TempDir& dir) {
  storage::StorageLocation location;
  location.data_dir = dir.path();
  return std::move(storage::OpenStorage(location)->tokens);
}

TEST(AuthenticatorTest, WithoutTokensTheRobotIdComesFromMetadata) {
  const Authenticator auth(nullptr, AuthMode::kOff);
  Metadata none;
  absl::StatusOr<Caller> missing =
      auth.Authenticate(none, ServerMetrics::kRecognize);
  EXPECT_EQ(missing.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(missing.status().message().find("x-robot-id"), std::string::npos);
  Metadata bad = {{"x-robot-id", "two words"}};
  EXPECT_EQ(auth.Authenticate(bad, ServerMetrics::kTeach).status().code(),
            absl::StatusCode::kInvalidArgument);
  Metadata good = {{"x-robot-id", "arm-7"}};
  absl::StatusOr<Caller> robot =
      auth.Authenticate(good, ServerMetrics::kBackup);
  ASSERT_TRUE(robot.ok());
  EXPECT_EQ(robot->requester.robot_id, "arm-7");
  EXPECT_EQ(robot->requester.token_id, "");
}

TEST(AuthenticatorTest, TokensCarryTheRobotAndItsRole) {
  testing::TempDir dir;
  std::unique_ptr<storage::TokenStore> tokens = OpenTokens(dir);
  const storage::NewToken eye =
      *tokens->Add("eye", "reader", 0, {}, storage::LocalOperator());
  const std::string reader = eye.secret;
  const std::string admin =
      tokens->Add("ops", "admin", 0, {}, storage::LocalOperator())->secret;
  const Authenticator auth(tokens.get(), AuthMode::kOn);

  Metadata none = {{"x-robot-id", "eye"}};  // not a credential with tokens
  EXPECT_EQ(auth.Authenticate(none, ServerMetrics::kRecognize).status().code(),
            absl::StatusCode::kUnauthenticated);
  Metadata wrong = {{"authorization", "Bearer objmem_wrong"}};
  EXPECT_EQ(auth.Authenticate(wrong, ServerMetrics::kRecognize).status().code(),
            absl::StatusCode::kUnauthenticated);

  const std::string reader_header = "Bearer " + reader;
  Metadata as_reader = {{"authorization", reader_header}};
  absl::StatusOr<Caller> robot =
      auth.Authenticate(as_reader, ServerMetrics::kRecognize);
  ASSERT_TRUE(robot.ok()) << robot.status();
  EXPECT_EQ(robot->requester.robot_id, "eye");
  // The audit trail's name for the token: its hash prefix, never it.
  EXPECT_EQ(robot->requester.token_id, eye.record.sha256_prefix);
  EXPECT_EQ(robot->requester.token_id.size(), 12u);
  absl::StatusOr<Caller> teach =
      auth.Authenticate(as_reader, ServerMetrics::kTeach);
  EXPECT_EQ(teach.status().code(), absl::StatusCode::kPermissionDenied);
  EXPECT_NE(teach.status().message().find("Teach needs teacher"),
            std::string::npos)
      << teach.status();

  const std::string admin_header = "Bearer " + admin;
  Metadata as_admin = {{"authorization", admin_header}};
  absl::StatusOr<Caller> ops =
      auth.Authenticate(as_admin, ServerMetrics::kBackup);
  ASSERT_TRUE(ops.ok()) << ops.status();
  EXPECT_EQ(ops->limits, storage::CallLimits{});  // the server's flags
}

// A token's own limits come with every call it makes.
TEST(AuthenticatorTest, ATokensLimitsComeWithItsCalls) {
  testing::TempDir dir;
  std::unique_ptr<storage::TokenStore> tokens = OpenTokens(dir);
  const storage::CallLimits limits{.max_calls_in_flight = 3,
                                   .max_calls_per_second = 2.5};
  const std::string secret =
      tokens->Add("cam", "reader", 0, limits, storage::LocalOperator())->secret;
  const Authenticator auth(tokens.get(), AuthMode::kOn);
  const std::string header = "Bearer " + secret;
  Metadata as_cam = {{"authorization", header}};
  absl::StatusOr<Caller> cam =
      auth.Authenticate(as_cam, ServerMetrics::kRecognize);
  ASSERT_TRUE(cam.ok()) << cam.status();
  EXPECT_EQ(cam->requester.robot_id, "cam");
  EXPECT_EQ(cam->limits, limits);
}

// --auth auto on loopback: open while the memory has no token, closed from
// the first one on, open again once the last is revoked; the token RPCs
// need an admin's token even while open, and under --auth off always fail.
TEST(AuthenticatorTest, TheFirstTokenClosesTheDoor) {
  testing::TempDir dir;
  std::unique_ptr<storage::TokenStore> tokens = OpenTokens(dir);
  const Authenticator auth(tokens.get(), AuthMode::kOnceAnyToken);
  Metadata named = {{"x-robot-id", "arm-7"}};
  EXPECT_EQ(auth.Authenticate(named, ServerMetrics::kTeach)->requester.robot_id,
            "arm-7");
  EXPECT_FALSE(auth.State()->tokens_required());
  EXPECT_EQ(AuthStateName(*auth.State()), "open");
  absl::StatusOr<Caller> add =
      auth.Authenticate(named, ServerMetrics::kAddToken);
  EXPECT_EQ(add.status().code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_NE(add.status().message().find("objmem-server token add"),
            std::string::npos)
      << add.status();

  const std::string admin =
      tokens->Add("ops", "admin", 0, {}, storage::LocalOperator())->secret;
  absl::StatusOr<Caller> refused =
      auth.Authenticate(named, ServerMetrics::kRecognize);
  EXPECT_EQ(refused.status().code(), absl::StatusCode::kUnauthenticated);
  EXPECT_EQ(refused.status().message().find(admin), std::string::npos);
  const std::string header = "Bearer " + admin;
  Metadata as_admin = {{"authorization", header}};
  EXPECT_EQ(
      auth.Authenticate(as_admin, ServerMetrics::kAddToken)->requester.robot_id,
      "ops");
  absl::StatusOr<AuthState> state = auth.State();
  ASSERT_TRUE(state.ok()) << state.status();
  EXPECT_TRUE(state->tokens_required());
  EXPECT_EQ(state->token_count, 1u);
  EXPECT_EQ(DescribeAuthState(*state), "tokens required (1 token)");

  ASSERT_TRUE(tokens->Revoke("ops", storage::LocalOperator()).ok());
  EXPECT_TRUE(auth.Authenticate(named, ServerMetrics::kRecognize).ok());

  // --auth off says what it leaves unchecked.
  (void)tokens->Add("ops", "admin", 0, {}, storage::LocalOperator());
  const Authenticator off(tokens.get(), AuthMode::kOff);
  EXPECT_TRUE(off.Authenticate(named, ServerMetrics::kTeach).ok());
  EXPECT_EQ(
      off.Authenticate(as_admin, ServerMetrics::kListTokens).status().code(),
      absl::StatusCode::kFailedPrecondition);
  EXPECT_EQ(DescribeAuthState(*off.State()), "off: 1 token not checked");
}

TEST(AuthenticatorTest, AnUnknownStoredRoleIsRefused) {
  testing::TempDir dir;
  std::unique_ptr<storage::TokenStore> tokens = OpenTokens(dir);
  const std::string token =
      tokens->Add("odd", "superuser", 0, {}, storage::LocalOperator())->secret;
  const Authenticator auth(tokens.get(), AuthMode::kOn);
  const std::string header = "Bearer " + token;
  Metadata metadata = {{"authorization", header}};
  absl::StatusOr<Caller> robot =
      auth.Authenticate(metadata, ServerMetrics::kRecognize);
  EXPECT_EQ(robot.status().code(), absl::StatusCode::kPermissionDenied);
  EXPECT_NE(robot.status().message().find("superuser"), std::string::npos)
      << robot.status();
}

TEST(AuthenticatorTest, RolesHaveNames) {
  EXPECT_EQ(*ParseRole("admin"), Role::kAdmin);
  EXPECT_EQ(RoleName(Role::kTeacher), "teacher");
  absl::StatusOr<Role> root = ParseRole("root");
  ASSERT_FALSE(root.ok());
  EXPECT_NE(root.status().message().find("reader, teacher or admin"),
            std::string::npos);
}

// Every RPC the service declares, read from its own descriptor: each is
// metered under its name (ServerMetrics::Rpc) and needs the role this table
// gives it. A new RPC fails here until it is given a role, and in the build
// until RequiredRole lists it.
TEST(AuthenticatorTest, EveryRpcOfTheServiceNeedsItsRole) {
  const std::map<std::string, Role> expected = {
      {"Teach", Role::kTeacher},         {"Recognize", Role::kReader},
      {"Correct", Role::kTeacher},       {"RecognizeStream", Role::kReader},
      {"ListCategories", Role::kReader}, {"ListInstances", Role::kReader},
      {"GetInstance", Role::kReader},    {"DeleteInstance", Role::kAdmin},
      {"ForgetCategory", Role::kAdmin},  {"GetMemoryInfo", Role::kReader},
      {"Backup", Role::kAdmin},          {"RecognizeScene", Role::kReader},
      {"TrackFrame", Role::kReader},     {"TrackScenes", Role::kReader},
      {"FindObjects", Role::kReader},    {"AddToken", Role::kAdmin},
      {"RevokeToken", Role::kAdmin},     {"ListTokens", Role::kAdmin},
      {"ListAudit", Role::kAdmin},       {"ListReview", Role::kReader},
      {"GetReviewEntry", Role::kReader}, {"AnswerReview", Role::kTeacher},
      {"ListSessions", Role::kReader},   {"GetSession", Role::kReader},
  };
  const google::protobuf::ServiceDescriptor* service =
      v1::TeachRequest::descriptor()->file()->FindServiceByName(
          "PerceptualMemory");
  ASSERT_NE(service, nullptr);
  EXPECT_EQ(static_cast<size_t>(service->method_count()), expected.size());
  EXPECT_EQ(static_cast<size_t>(ServerMetrics::kRpcCount), expected.size());
  for (int m = 0; m < service->method_count(); ++m) {
    const std::string name = service->method(m)->name();
    SCOPED_TRACE(name);
    auto role = expected.find(name);
    ASSERT_NE(role, expected.end()) << "no role chosen for this RPC";
    int metered = -1;
    for (int r = 0; r < ServerMetrics::kRpcCount; ++r) {
      if (ServerMetrics::RpcName(static_cast<ServerMetrics::Rpc>(r)) == name) {
        metered = r;
      }
    }
    ASSERT_GE(metered, 0) << "no ServerMetrics::Rpc of this name";
    EXPECT_EQ(RequiredRole(static_cast<ServerMetrics::Rpc>(metered)),
              role->second);
  }
  // A value that is no RPC passes only an admin.
  EXPECT_EQ(RequiredRole(ServerMetrics::kRpcCount), Role::kAdmin);
}

}  // namespace
}  // namespace objmem::server
