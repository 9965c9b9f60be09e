// Issue 6 §1–2: TLS on the port, per-robot bearer tokens and roles, on the
// real binaries (objmem-server, its `token` verbs, the objmem CLI).
#include <gtest/gtest.h>
#include <signal.h>
#include <stdlib.h>
#include <sys/stat.h>

#include <chrono>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <thread>

#include "absl/strings/str_cat.h"
#include "absl/strings/strip.h"
#include "evaluation/synthetic_scene.h"
#include "tests/server/server_test_support.h"
#include "tests/test_data.h"

namespace objmem {
namespace {

using client::ClientCredentials;
using client::MemoryClient;
using testing::ReadTextFile;
using testing::RunCommand;
using testing::SampleCloud;
using testing::ServerProcess;
using testing::TempDir;

// `objmem-server token add`: prints the new token.
std::string AddToken(const std::string& data, const std::string& robot,
                     const std::string& role) {
  std::string out;
  EXPECT_EQ(
      RunCommand(absl::StrCat(OBJMEM_SERVER_BINARY, " token add --data-dir ",
                              data, " --robot ", robot, " --role ", role),
                 out),
      0)
      << out;
  return std::string(absl::StripAsciiWhitespace(out));
}

MemoryClient WithToken(const ServerProcess& server, const std::string& token,
                       const std::string& claimed_robot = "claimed") {
  ClientCredentials credentials;
  credentials.token = token;
  return MemoryClient(server.address(), claimed_robot, std::chrono::seconds(10),
                      credentials);
}

// Whether the client's Recognize is refused UNAUTHENTICATED within
// `bound`, polling.
bool RefusedWithin(MemoryClient& client, const PointCloud& cloud,
                   std::chrono::milliseconds bound) {
  const auto deadline = std::chrono::steady_clock::now() + bound;
  while (std::chrono::steady_clock::now() < deadline) {
    if (client.Recognize(cloud).status().code() ==
        absl::StatusCode::kUnauthenticated) {
      return true;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return false;
}

// `objmem ARGS --server ADDRESS [--token TOKEN] 2>&1`: its exit code, with
// its output in `out`.
int Objmem(const ServerProcess& server, const std::string& args,
           const std::string& token, std::string& out) {
  return RunCommand(
      absl::StrCat(OBJMEM_CLI_BINARY, " ", args, " --server ", server.address(),
                   token.empty() ? "" : " --token " + token, " 2>&1"),
      out);
}

// A server on a memory whose one token, robot "ops"'s, is an admin's
// (made by the bootstrap, `objmem-server token add`), and a client of it.
class AdminsServerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(server.WaitForPort(std::chrono::seconds(10)));
    client = std::make_unique<MemoryClient>(WithToken(server, admin));
    ASSERT_TRUE(client->WaitUntilServing(std::chrono::seconds(10)).ok());
  }
  // The admin's client, made once the server's port is known.
  MemoryClient& as_admin() { return *client; }

  TempDir dir;
  const std::string data = dir.path() + "/data";
  const std::string admin = AddToken(data, "ops", "admin");
  ServerProcess server{data};
  std::unique_ptr<MemoryClient> client;
};

// The last line of a command's output.
std::string LastLine(const std::string& out) {
  std::string trimmed(absl::StripTrailingAsciiWhitespace(out));
  return trimmed.substr(trimmed.rfind('\n') + 1);
}

TEST(AuthTest, TokensAndRolesDecideWhoMayDoWhat) {
  TempDir dir;
  const std::string data = dir.path() + "/data";
  const std::string reader = AddToken(data, "camera-1", "reader");
  const std::string teacher = AddToken(data, "arm-7", "teacher");
  const std::string admin = AddToken(data, "operator", "admin");
  ASSERT_EQ(reader.rfind("objmem_", 0), 0u) << reader;
  ServerProcess server(data, {"--auth", "on"});
  ASSERT_TRUE(server.WaitForPort(std::chrono::seconds(10)));
  MemoryClient as_teacher = WithToken(server, teacher, "impostor");
  ASSERT_TRUE(as_teacher.WaitUntilServing(std::chrono::seconds(10)).ok());
  const PointCloud cup = SampleCloud("cup", 0);

  // No token, a wrong one: UNAUTHENTICATED, for reads and writes alike.
  MemoryClient anonymous(server.address(), "anonymous");
  EXPECT_EQ(anonymous.GetMemoryInfo().status().code(),
            absl::StatusCode::kUnauthenticated);
  EXPECT_EQ(anonymous.Teach("cup", cup).status().code(),
            absl::StatusCode::kUnauthenticated);
  EXPECT_EQ(WithToken(server, "objmem_" + std::string(48, '0'))
                .Recognize(cup)
                .status()
                .code(),
            absl::StatusCode::kUnauthenticated);

  // The teacher teaches; provenance names the token's robot, not the claim.
  absl::StatusOr<int64_t> id = as_teacher.Teach("cup", cup);
  ASSERT_TRUE(id.ok()) << id.status();
  EXPECT_EQ(as_teacher.GetInstance(*id)->robot_id(), "arm-7");

  // The reader recognizes and reads (every read RPC, a scene included) but
  // may not teach; the teacher may not delete.
  MemoryClient as_reader = WithToken(server, reader);
  EXPECT_TRUE(as_reader.Recognize(cup).ok());
  absl::StatusOr<SyntheticScene> frame =
      RenderSyntheticScene({&cup}, SyntheticSceneOptions{});
  ASSERT_TRUE(frame.ok()) << frame.status();
  absl::StatusOr<v1::RecognizeSceneResponse> scene =
      as_reader.RecognizeScene(frame->cloud);
  ASSERT_TRUE(scene.ok()) << scene.status();
  ASSERT_EQ(scene->objects_size(), 1) << scene->reason();
  EXPECT_EQ(scene->objects(0).recognition().label(), "cup");
  EXPECT_EQ(anonymous.RecognizeScene(frame->cloud).status().code(),
            absl::StatusCode::kUnauthenticated);
  EXPECT_TRUE(as_reader.ListCategories().ok());
  EXPECT_TRUE(as_reader.GetInstance(*id).ok());
  EXPECT_EQ(anonymous.ListCategories().status().code(),
            absl::StatusCode::kUnauthenticated);
  EXPECT_EQ(anonymous.GetInstance(*id).status().code(),
            absl::StatusCode::kUnauthenticated);
  absl::Status denied = as_reader.Teach("cup", cup).status();
  EXPECT_EQ(denied.code(), absl::StatusCode::kPermissionDenied);
  EXPECT_NE(denied.message().find("needs teacher"), std::string::npos)
      << denied;
  EXPECT_EQ(as_teacher.DeleteInstance(*id).code(),
            absl::StatusCode::kPermissionDenied);
  EXPECT_EQ(as_teacher.Backup(dir.path() + "/copy.db").status().code(),
            absl::StatusCode::kPermissionDenied);
  MemoryClient as_admin = WithToken(server, admin);
  EXPECT_TRUE(as_admin.Backup(dir.path() + "/copy.db").ok());
  EXPECT_TRUE(as_admin.DeleteInstance(*id).ok());

  // Tokens added and revoked in the database while the server runs count
  // within the token store's refresh.
  const std::string late = AddToken(data, "arm-8", "teacher");
  std::this_thread::sleep_for(storage::TokenStore::kMissRefresh);
  EXPECT_TRUE(WithToken(server, late).Teach("cup", cup).ok());
  std::string out;
  ASSERT_EQ(
      RunCommand(absl::StrCat(OBJMEM_SERVER_BINARY, " token revoke --data-dir ",
                              data, " --robot arm-8"),
                 out),
      0)
      << out;
  MemoryClient as_late = WithToken(server, late);
  EXPECT_TRUE(RefusedWithin(
      as_late, cup,
      storage::TokenStore::kRefresh + std::chrono::milliseconds(500)));
  // The list shows robots and roles, never a token.
  ASSERT_EQ(RunCommand(absl::StrCat(OBJMEM_SERVER_BINARY,
                                    " token list --data-dir ", data),
                       out),
            0);
  EXPECT_NE(out.find("camera-1\treader"), std::string::npos) << out;
  EXPECT_EQ(out.find(teacher.substr(7)), std::string::npos) << out;
  EXPECT_EQ(out.find("arm-8"), std::string::npos) << out;

  // The CLI: a refused call exits non-zero naming the status; --token and
  // OBJMEM_TOKEN both work.
  const std::string cli =
      absl::StrCat(OBJMEM_CLI_BINARY, " info --server ", server.address());
  EXPECT_EQ(RunCommand(cli + " --timeout 5 2>&1", out), 1);
  EXPECT_NE(out.find("UNAUTHENTICATED"), std::string::npos) << out;
  EXPECT_EQ(RunCommand(cli + " --token " + reader + " 2>&1", out), 0) << out;
  EXPECT_EQ(RunCommand("OBJMEM_TOKEN=" + reader + " " + cli + " 2>&1", out), 0)
      << out;
  EXPECT_EQ(RunCommand(absl::StrCat(OBJMEM_CLI_BINARY, " teach --server ",
                                    server.address(), " --token ", reader,
                                    " --label cup ", testing::SampleDataDir(),
                                    "/cup/cup_0.pcd 2>&1"),
                       out),
            1);
  EXPECT_NE(out.find("PERMISSION_DENIED"), std::string::npos) << out;
  // Bad role or robot for a new token: a clear usage error.
  EXPECT_NE(
      RunCommand(absl::StrCat(OBJMEM_SERVER_BINARY, " token add --data-dir ",
                              data, " --robot x --role king 2>&1"),
                 out),
      0);
  EXPECT_NE(out.find("reader, teacher or admin"), std::string::npos) << out;
}

// Issue 45 §1: tokens managed on a running server over gRPC (the objmem
// CLI), the door that closes once a token exists on loopback too, and
// --auth off said aloud.
TEST(AuthTest, TokensAreManagedOnARunningServer) {
  TempDir dir;
  const std::string data = dir.path() + "/data";
  ServerProcess server(data);
  ASSERT_TRUE(server.WaitForPort(std::chrono::seconds(10)));
  MemoryClient named(server.address(), "arm-1");
  ASSERT_TRUE(named.WaitUntilServing(std::chrono::seconds(10)).ok());
  const PointCloud cup = SampleCloud("cup", 0);
  std::string out;

  // No token yet: open on loopback, and the token verbs say how to begin.
  EXPECT_EQ(named.GetMemoryInfo()->auth(), "open");
  EXPECT_TRUE(named.Teach("cup", cup).ok());
  EXPECT_EQ(Objmem(server, "token list", "", out), 1);
  EXPECT_NE(out.find("FAILED_PRECONDITION"), std::string::npos) << out;
  EXPECT_NE(out.find("objmem-server token add"), std::string::npos) << out;

  // The bootstrap, with the server running: the door closes to calls
  // without a token within the store's refresh.
  const std::string admin = AddToken(data, "ops", "admin");
  EXPECT_TRUE(RefusedWithin(
      named, cup,
      storage::TokenStore::kRefresh + std::chrono::milliseconds(500)));
  MemoryClient as_admin = WithToken(server, admin);
  absl::StatusOr<v1::GetMemoryInfoResponse> info = as_admin.GetMemoryInfo();
  ASSERT_TRUE(info.ok()) << info.status();
  EXPECT_EQ(info->auth(), "on");
  EXPECT_EQ(info->token_count(), 1);
  ASSERT_EQ(Objmem(server, "info", admin, out), 0) << out;
  EXPECT_NE(out.find("auth\ton"), std::string::npos) << out;

  // An admin adds a teacher's token: its secret is the last line, and it
  // works at its first call.
  ASSERT_EQ(
      Objmem(server, "token add --robot arm-2 --role teacher", admin, out), 0)
      << out;
  const std::string teacher = LastLine(out);
  ASSERT_EQ(teacher.rfind("objmem_", 0), 0u) << out;
  MemoryClient as_teacher = WithToken(server, teacher);
  absl::StatusOr<int64_t> taught = as_teacher.Teach("cup", cup);
  ASSERT_TRUE(taught.ok()) << taught.status();
  EXPECT_EQ(as_teacher.GetInstance(*taught)->robot_id(), "arm-2");

  // Only an admin manages tokens; the refusal names the role needed.
  EXPECT_EQ(Objmem(server, "token list", teacher, out), 1);
  EXPECT_NE(out.find("PERMISSION_DENIED"), std::string::npos) << out;
  EXPECT_NE(out.find("ListTokens needs admin"), std::string::npos) << out;

  // The list: robots, roles and uses, never a secret.
  ASSERT_EQ(Objmem(server, "token list --json", admin, out), 0) << out;
  const nlohmann::json listed = nlohmann::json::parse(out);
  ASSERT_EQ(listed["tokens"].size(), 2u) << out;
  for (const nlohmann::json& token : listed["tokens"]) {
    EXPECT_GT(token["last_used_unix_micros"].get<int64_t>(), 0) << token;
  }
  EXPECT_EQ(listed["tokens"][0]["robot_id"], "arm-2");  // by robot
  EXPECT_EQ(listed["tokens"][0]["role"], "teacher");
  EXPECT_EQ(out.find(teacher.substr(7)), std::string::npos) << out;
  EXPECT_EQ(out.find(admin.substr(7)), std::string::npos) << out;
  ASSERT_EQ(Objmem(server, "token list", admin, out), 0) << out;
  EXPECT_NE(out.find("arm-2"), std::string::npos) << out;

  // Bad requests change nothing.
  EXPECT_EQ(Objmem(server, "token add --robot x --role king", admin, out), 1);
  EXPECT_NE(out.find("INVALID_ARGUMENT"), std::string::npos) << out;
  EXPECT_NE(out.find("reader, teacher or admin"), std::string::npos) << out;
  EXPECT_EQ(
      Objmem(server, "token add --robot 'two words' --role reader", admin, out),
      1);
  EXPECT_NE(out.find("robot id is 'two words'; it must be"), std::string::npos)
      << out;
  EXPECT_EQ(Objmem(server, "token revoke --robot nobody", admin, out), 1);
  EXPECT_NE(out.find("NOT_FOUND"), std::string::npos) << out;
  EXPECT_EQ(as_admin.ListTokens()->tokens_size(), 2);

  // Revoked through the server: refused at its next call, without a word
  // of the secret.
  ASSERT_EQ(Objmem(server, "token revoke --robot arm-2", admin, out), 0) << out;
  absl::Status refused = as_teacher.Teach("cup", cup).status();
  EXPECT_EQ(refused.code(), absl::StatusCode::kUnauthenticated) << refused;
  EXPECT_NE(refused.message().find("unknown or revoked"), std::string::npos);
  EXPECT_EQ(refused.message().find(teacher.substr(7)), std::string::npos);

  // --auth off with tokens present says so at start and in the info.
  ASSERT_EQ(server.Stop(SIGTERM, std::chrono::seconds(10)), 0);
  ServerProcess off(data, {"--auth", "off"});
  ASSERT_TRUE(off.WaitForPort(std::chrono::seconds(10)));
  MemoryClient unchecked(off.address(), "arm-1");
  ASSERT_TRUE(unchecked.WaitUntilServing(std::chrono::seconds(10)).ok());
  EXPECT_EQ(unchecked.GetMemoryInfo()->auth(), "off");
  EXPECT_TRUE(unchecked.Teach("cup", cup).ok());
  EXPECT_NE(ReadTextFile(off.log_path()).find("auth off: 1 token not checked"),
            std::string::npos)
      << ReadTextFile(off.log_path());
}

// Issue 45 §2: a token's own limits, from `objmem token add` against the
// running server: listed, and binding that robot's calls alone.
TEST_F(AdminsServerTest, ATokensOwnLimitsFromTheCommandLine) {
  std::string out;
  ASSERT_EQ(Objmem(server,
                   "token add --robot slow --role reader "
                   "--max-calls-in-flight 2 --max-calls-per-second 1",
                   admin, out),
            0)
      << out;
  const std::string slow = LastLine(out);
  ASSERT_EQ(slow.rfind("objmem_", 0), 0u) << out;

  ASSERT_EQ(Objmem(server, "token list --json", admin, out), 0) << out;
  const nlohmann::json listed = nlohmann::json::parse(out)["tokens"];
  ASSERT_EQ(listed.size(), 2u) << out;
  EXPECT_FALSE(listed[0].contains("max_calls_per_second")) << out;  // ops
  EXPECT_EQ(listed[1]["max_calls_in_flight"], 2) << out;
  EXPECT_EQ(listed[1]["max_calls_per_second"], 1.0) << out;
  ASSERT_EQ(Objmem(server, "token list", admin, out), 0) << out;
  EXPECT_NE(out.find("server's"), std::string::npos) << out;

  MemoryClient as_slow = WithToken(server, slow);
  EXPECT_TRUE(as_slow.ListCategories().ok());
  const absl::Status over = as_slow.ListCategories().status();
  EXPECT_EQ(over.code(), absl::StatusCode::kResourceExhausted) << over;
  EXPECT_NE(over.message().find("robot slow is over its rate of 1 calls a "
                                "second (its token's max_calls_per_second)"),
            std::string::npos)
      << over;
  for (int i = 0; i < 5; ++i) EXPECT_TRUE(as_admin().ListCategories().ok());

  EXPECT_EQ(Objmem(server,
                   "token add --robot x --role reader --max-calls-in-flight "
                   "100001",
                   admin, out),
            1);
  EXPECT_NE(out.find("max_calls_in_flight must be 0 (no limit) to 100000"),
            std::string::npos)
      << out;
  EXPECT_EQ(as_admin().ListTokens()->tokens_size(), 2);
}

// `objmem audit`: who changed the memory and its tokens, an admin's to
// read, each change with the token it came with.
TEST_F(AdminsServerTest, TheAuditTrailFromTheCommandLine) {
  std::string out;
  ASSERT_EQ(
      Objmem(server, "token add --robot arm-2 --role teacher", admin, out), 0)
      << out;
  const std::string teacher = LastLine(out);
  MemoryClient as_teacher = WithToken(server, teacher);
  absl::StatusOr<int64_t> taught =
      as_teacher.Teach("cup", SampleCloud("cup", 0));
  ASSERT_TRUE(taught.ok()) << taught.status();
  ASSERT_TRUE(as_admin().DeleteInstance(*taught).ok());

  EXPECT_EQ(Objmem(server, "audit", teacher, out), 1);
  EXPECT_NE(out.find("ListAudit needs admin"), std::string::npos) << out;
  ASSERT_EQ(Objmem(server, "audit --json", admin, out), 0) << out;
  const nlohmann::json audit = nlohmann::json::parse(out);
  ASSERT_EQ(audit["entries"].size(), 4u) << out;
  std::map<std::string, std::string> token_ids;
  absl::StatusOr<v1::ListTokensResponse> tokens = as_admin().ListTokens();
  ASSERT_TRUE(tokens.ok()) << tokens.status();
  for (const v1::TokenInfo& token : tokens->tokens()) {
    token_ids[token.robot_id()] = token.sha256_prefix();
  }
  const nlohmann::json& deleted = audit["entries"][0];
  EXPECT_EQ(deleted["action"], "delete");
  EXPECT_EQ(deleted["robot_id"], "ops");
  EXPECT_EQ(deleted["token_id"], token_ids["ops"]);
  EXPECT_EQ(deleted["instance_id"], *taught);
  const nlohmann::json& teach = audit["entries"][1];
  EXPECT_EQ(teach["action"], "teach");
  EXPECT_EQ(teach["robot_id"], "arm-2");
  EXPECT_EQ(teach["token_id"], token_ids["arm-2"]);
  EXPECT_EQ(teach["memory_version"].get<int64_t>() + 1,
            deleted["memory_version"].get<int64_t>());
  EXPECT_EQ(audit["entries"][2]["action"], "add-token");
  EXPECT_EQ(audit["entries"][2]["target"], "arm-2");
  EXPECT_EQ(audit["entries"][2]["role"], "teacher");
  EXPECT_EQ(audit["entries"][3]["robot_id"], "objmem-server");  // offline
  EXPECT_EQ(out.find(teacher.substr(7)), std::string::npos) << out;

  // The table, one robot's, and the filters' errors.
  ASSERT_EQ(Objmem(server, "audit --robot arm-2", admin, out), 0) << out;
  EXPECT_NE(out.find("teach"), std::string::npos) << out;
  EXPECT_NE(out.find(token_ids["arm-2"]), std::string::npos) << out;
  EXPECT_EQ(out.find("delete"), std::string::npos) << out;
  ASSERT_EQ(Objmem(server, "audit --since 1h --limit 1 --json", admin, out), 0)
      << out;
  EXPECT_EQ(nlohmann::json::parse(out)["entries"].size(), 1u) << out;
  ASSERT_EQ(
      Objmem(server, "audit --since 2999-01-01T00:00:00Z --json", admin, out),
      0)
      << out;
  EXPECT_EQ(nlohmann::json::parse(out)["entries"].size(), 0u) << out;
  EXPECT_EQ(Objmem(server, "audit --since yesterday", admin, out), 1);
  EXPECT_NE(out.find("--since is 'yesterday'"), std::string::npos) << out;
  EXPECT_EQ(Objmem(server, "audit --limit 5000", admin, out), 1);
  EXPECT_NE(out.find("limit is 5000; it must be 1 to 1000"), std::string::npos)
      << out;
}

// The one-time option: the first admin token of a memory with none, in a
// new file only its owner reads; ignored once tokens exist; refused over a
// file that is there already.
TEST(AuthTest, TheFirstAdminTokenFromAFile) {
  TempDir dir;
  const std::string data = dir.path() + "/data";
  const std::string file = dir.path() + "/admin-token";
  std::string token;
  {
    ServerProcess server(data, {"--admin-token-file", file});
    ASSERT_TRUE(server.WaitForPort(std::chrono::seconds(10)));
    token = std::string(absl::StripAsciiWhitespace(ReadTextFile(file)));
    ASSERT_EQ(token.rfind("objmem_", 0), 0u) << token;
    struct stat st {};
    ASSERT_EQ(stat(file.c_str(), &st), 0);
    EXPECT_EQ(st.st_mode & 0777, 0600u);
    MemoryClient as_admin = WithToken(server, token);
    ASSERT_TRUE(as_admin.WaitUntilServing(std::chrono::seconds(10)).ok());
    absl::StatusOr<v1::ListTokensResponse> tokens = as_admin.ListTokens();
    ASSERT_TRUE(tokens.ok()) << tokens.status();
    ASSERT_EQ(tokens->tokens_size(), 1);
    EXPECT_EQ(tokens->tokens(0).robot_id(), "admin");
    EXPECT_EQ(tokens->tokens(0).role(), "admin");
    ASSERT_EQ(server.Stop(SIGTERM, std::chrono::seconds(10)), 0);
  }
  {
    // Tokens exist: the option is a no-op, the file and token unchanged.
    ServerProcess again(data, {"--admin-token-file", file});
    ASSERT_TRUE(again.WaitForPort(std::chrono::seconds(10)));
    EXPECT_EQ(std::string(absl::StripAsciiWhitespace(ReadTextFile(file))),
              token);
    MemoryClient as_admin = WithToken(again, token);
    ASSERT_TRUE(as_admin.WaitUntilServing(std::chrono::seconds(10)).ok());
    EXPECT_EQ(as_admin.ListTokens()->tokens_size(), 1);
  }
  // A memory without tokens and a file there already: a clear refusal.
  const std::string other = dir.path() + "/other";
  ServerProcess refused(other, {"--admin-token-file", file});
  EXPECT_FALSE(refused.WaitForPort(std::chrono::seconds(10)));
  EXPECT_EQ(refused.Stop(SIGTERM, std::chrono::seconds(5)), 1);
  const std::string log = ReadTextFile(refused.log_path());
  EXPECT_NE(log.find("--admin-token-file"), std::string::npos) << log;
  EXPECT_NE(log.find("must be a new file"), std::string::npos) << log;
}

TEST(AuthTest, TlsWithATestCaAndPlaintextOnlyOnLoopback) {
  TempDir dir;
  const std::string ca = dir.path() + "/ca";
  std::string out;
  ASSERT_EQ(RunCommand(absl::StrCat("bash ", OBJMEM_SOURCE_DIR,
                                    "/deploy/make-test-ca.sh ", ca, " 2>&1"),
                       out),
            0)
      << out;
  const std::string data = dir.path() + "/data";
  ServerProcess server(
      data, {"--tls-cert", ca + "/server.pem", "--tls-key", ca + "/server.key",
             "--tls-client-ca", ca + "/ca.pem"});
  ASSERT_TRUE(server.WaitForPort(std::chrono::seconds(10)));
  ClientCredentials tls;
  tls.tls_ca_pem = ReadTextFile(ca + "/ca.pem");
  tls.tls_cert_pem = ReadTextFile(ca + "/client.pem");
  tls.tls_key_pem = ReadTextFile(ca + "/client.key");
  MemoryClient secure(server.address(), "arm", std::chrono::seconds(10), tls);
  ASSERT_TRUE(secure.WaitUntilServing(std::chrono::seconds(10)).ok());
  EXPECT_TRUE(secure.Teach("cup", SampleCloud("cup", 0)).ok());
  // Plaintext, or TLS without the client certificate, gets nowhere.
  MemoryClient plain(server.address(), "arm", std::chrono::seconds(3));
  EXPECT_EQ(plain.GetMemoryInfo().status().code(),
            absl::StatusCode::kUnavailable);
  ClientCredentials no_cert;
  no_cert.tls_ca_pem = tls.tls_ca_pem;
  EXPECT_FALSE(
      MemoryClient(server.address(), "arm", std::chrono::seconds(3), no_cert)
          .GetMemoryInfo()
          .ok());
  EXPECT_EQ(server.Stop(SIGTERM, std::chrono::seconds(10)), 0);
  EXPECT_NE(ReadTextFile(server.log_path()).find("TLS"), std::string::npos);

  // Beyond loopback: plaintext is refused, and with TLS tokens are on by
  // default. The CLI speaks TLS with --tls-ca.
  ServerProcess refused(dir.path() + "/open", {"--listen", "0.0.0.0:0"});
  EXPECT_EQ(refused.Stop(0, std::chrono::seconds(10)), 1);
  EXPECT_NE(ReadTextFile(refused.log_path()).find("loopback only"),
            std::string::npos)
      << ReadTextFile(refused.log_path());
  const std::string open_data = dir.path() + "/open2";
  const std::string reader = AddToken(open_data, "camera", "reader");
  ServerProcess open(open_data,
                     {"--listen", "0.0.0.0:0", "--tls-cert", ca + "/server.pem",
                      "--tls-key", ca + "/server.key"});
  ASSERT_TRUE(open.WaitForPort(std::chrono::seconds(10)));
  const std::string cli =
      absl::StrCat(OBJMEM_CLI_BINARY, " info --server ", open.address(),
                   " --tls-ca ", ca, "/ca.pem");
  EXPECT_EQ(RunCommand(cli + " --timeout 5 2>&1", out), 1);
  EXPECT_NE(out.find("UNAUTHENTICATED"), std::string::npos) << out;
  EXPECT_EQ(RunCommand(cli + " --token " + reader + " 2>&1", out), 0) << out;

  // A CA that cannot be read (a folder) or is empty is a usage error naming
  // the option and the file, never a plaintext call to a loopback server,
  // which would answer it.
  ServerProcess local(dir.path() + "/local");
  ASSERT_TRUE(local.WaitForPort(std::chrono::seconds(10)));
  const std::string empty = dir.path() + "/empty.pem";
  std::ofstream{empty};
  for (const std::string& bad : {ca, empty}) {
    SCOPED_TRACE(bad);
    EXPECT_EQ(
        RunCommand(absl::StrCat(OBJMEM_CLI_BINARY, " info --server ",
                                local.address(), " --tls-ca ", bad, " 2>&1"),
                   out),
        2)
        << out;
    EXPECT_NE(out.find("--tls-ca"), std::string::npos) << out;
    EXPECT_NE(out.find(bad + " cannot be read, or is empty"), std::string::npos)
        << out;
  }
}

}  // namespace
}  // namespace objmem
