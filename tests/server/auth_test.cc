// Issue 6 §1–2: TLS on the port, per-robot bearer tokens and roles, on the
// real binaries (objmem-server, its `token` verbs, the objmem CLI).
#include <gtest/gtest.h>
#include <signal.h>
#include <stdlib.h>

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

  // Tokens added and revoked while the server runs count at the next call.
  const std::string late = AddToken(data, "arm-8", "teacher");
  EXPECT_TRUE(WithToken(server, late).Teach("cup", cup).ok());
  std::string out;
  ASSERT_EQ(
      RunCommand(absl::StrCat(OBJMEM_SERVER_BINARY, " token revoke --data-dir ",
                              data, " --robot arm-8"),
                 out),
      0)
      << out;
  EXPECT_EQ(WithToken(server, late).Teach("cup", cup).status().code(),
            absl::StatusCode::kUnauthenticated);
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
}

}  // namespace
}  // namespace objmem
