// The Prometheus endpoint of a real server, scraped over HTTP on loopback.
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <fstream>

#include "absl/strings/str_cat.h"
#include "server/objmem_server.h"
#include "tests/server/server_test_support.h"
#include "tests/test_data.h"

namespace objmem {
namespace {

using client::MemoryClient;
using testing::SampleCloud;

std::string HttpGet(int port, const std::string& path) {
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_port = htons(static_cast<uint16_t>(port));
  inet_pton(AF_INET, "127.0.0.1", &address.sin_addr);
  if (connect(fd, reinterpret_cast<sockaddr*>(&address), sizeof(address)) !=
      0) {
    close(fd);
    return "";
  }
  const std::string request = "GET " + path + " HTTP/1.0\r\n\r\n";
  send(fd, request.data(), request.size(), 0);
  std::string response;
  char buffer[4096];
  for (ssize_t n; (n = recv(fd, buffer, sizeof(buffer), 0)) > 0;)
    response.append(buffer, n);
  close(fd);
  return response;
}

// The value of the sample line starting with `series` (e.g.
// 'objmem_requests_total{rpc="Teach",code="OK"}'), or -1.
double Sample(const std::string& text, const std::string& series) {
  const size_t at = text.find("\n" + series + " ");
  if (at == std::string::npos) return -1;
  return std::stod(text.substr(at + series.size() + 2));
}

TEST(ServerMetricsTest, CountersMoveWithTheCalls) {
  testing::TempDir dir;
  server::ServerOptions options;
  options.listen = "127.0.0.1:0";
  options.storage.data_dir = dir.path() + "/data";
  options.metrics_listen = "127.0.0.1:0";
  absl::StatusOr<std::unique_ptr<server::ObjmemServer>> server =
      server::ObjmemServer::Start(options);
  ASSERT_TRUE(server.ok()) << server.status();
  ASSERT_TRUE((*server)->WaitUntilLoaded().ok());
  ASSERT_GT((*server)->metrics_port(), 0);
  MemoryClient client(absl::StrCat("127.0.0.1:", (*server)->port()), "metered");

  const std::string before = HttpGet((*server)->metrics_port(), "/metrics");
  ASSERT_NE(before.find("200 OK"), std::string::npos) << before;
  EXPECT_EQ(Sample(before, "objmem_memory_instances"), 0);
  EXPECT_EQ(Sample(before, "objmem_storage_commit_seconds_count"), 0);

  ASSERT_TRUE(client.Teach("cup", SampleCloud("cup", 0)).ok());
  ASSERT_TRUE(client.Teach("fork", SampleCloud("fork", 0)).ok());
  EXPECT_FALSE(client.Teach("", SampleCloud("fork", 1)).ok());
  absl::StatusOr<v1::RecognizeResponse> seen =
      client.Recognize(SampleCloud("cup", 1));
  ASSERT_TRUE(seen.ok());
  ASSERT_TRUE(client.CorrectById("mug", seen->recognition_id()).ok());
  EXPECT_FALSE(client.CorrectById("mug", "no-such-id").ok());

  const std::string after = HttpGet((*server)->metrics_port(), "/metrics");
  EXPECT_EQ(Sample(after, "objmem_requests_total{rpc=\"Teach\",code=\"OK\"}"),
            2)
      << after;
  EXPECT_EQ(
      Sample(after,
             "objmem_requests_total{rpc=\"Teach\",code=\"INVALID_ARGUMENT\"}"),
      1);
  EXPECT_EQ(
      Sample(after, "objmem_requests_total{rpc=\"Recognize\",code=\"OK\"}"), 1);
  EXPECT_EQ(Sample(after,
                   "objmem_requests_total{rpc=\"Correct\",code=\"NOT_FOUND\"}"),
            1);
  EXPECT_EQ(Sample(after, "objmem_request_seconds_count{rpc=\"Recognize\"}"),
            1);
  EXPECT_EQ(
      Sample(after, "objmem_request_seconds_bucket{rpc=\"Teach\",le=\"+Inf\"}"),
      3);
  EXPECT_EQ(Sample(after, "objmem_correct_by_id_total{result=\"hit\"}"), 1);
  EXPECT_EQ(Sample(after, "objmem_correct_by_id_total{result=\"miss\"}"), 1);
  EXPECT_GE(Sample(after, "objmem_storage_commit_seconds_count"), 1);
  EXPECT_EQ(Sample(after, "objmem_memory_instances"), 3);
  EXPECT_EQ(Sample(after, "objmem_memory_categories"), 3);
  EXPECT_EQ(Sample(after, "objmem_memory_descriptor_bytes"), 3 * 675 * 4);
  EXPECT_NE(HttpGet((*server)->metrics_port(), "/other").find("404"),
            std::string::npos);
}

TEST(ServerMetricsTest, TheEndpointIsLoopbackOnly) {
  testing::TempDir dir;
  server::ServerOptions options;
  options.listen = "127.0.0.1:0";
  options.storage.data_dir = dir.path() + "/data";
  options.metrics_listen = "0.0.0.0:0";
  absl::StatusOr<std::unique_ptr<server::ObjmemServer>> server =
      server::ObjmemServer::Start(options);
  ASSERT_FALSE(server.ok());
  EXPECT_EQ(server.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(server.status().message().find("loopback"), std::string::npos);
}

}  // namespace
}  // namespace objmem

namespace objmem::server {
namespace {

// The text itself, rendered without a server, and checked by Prometheus's
// own linter where it is installed.
TEST(ServerMetricsRenderTest, TextIsValidExpositionFormat) {
  ServerMetrics metrics([] { return ServerMetrics::MemoryGauges{7, 3, 1260}; });
  metrics.RecordCall(ServerMetrics::kTeach, absl::StatusCode::kOk, 0.002);
  metrics.RecordCall(ServerMetrics::kTeach, absl::StatusCode::kOk, 0.0002);
  metrics.RecordCall(ServerMetrics::kRecognize,
                     absl::StatusCode::kInvalidArgument, 0.3);
  metrics.RecordCorrectById(true);
  metrics.RecordCorrectById(false);
  metrics.RecordCorrectById(false);
  metrics.RecordCommit(0.004);
  const std::string text = metrics.Render();
  EXPECT_EQ(Sample(text, "objmem_requests_total{rpc=\"Teach\",code=\"OK\"}"),
            2);
  EXPECT_EQ(Sample(text,
                   "objmem_requests_total{rpc=\"Recognize\",code="
                   "\"INVALID_ARGUMENT\"}"),
            1);
  EXPECT_EQ(Sample(text, "objmem_correct_by_id_total{result=\"miss\"}"), 2);
  EXPECT_EQ(Sample(text, "objmem_memory_instances"), 7);
  EXPECT_EQ(Sample(text, "objmem_memory_descriptor_bytes"), 1260);
  // Histogram buckets are cumulative and end in +Inf = _count.
  EXPECT_EQ(Sample(text,
                   "objmem_request_seconds_bucket{rpc="
                   "\"Teach\",le=\"0.00025\"}"),
            1);
  EXPECT_EQ(Sample(text,
                   "objmem_request_seconds_bucket{rpc="
                   "\"Teach\",le=\"+Inf\"}"),
            2);
  EXPECT_EQ(Sample(text,
                   "objmem_request_seconds_count{rpc="
                   "\"Teach\"}"),
            2);

  std::string promtool;
  if (::objmem::testing::RunCommand("command -v promtool", promtool) != 0) {
    GTEST_SKIP() << "promtool (Debian package prometheus) is not installed; "
                    "the text was checked by the assertions above only";
  }
  testing::TempDir dir;
  const std::string file = dir.path() + "/metrics.txt";
  std::ofstream(file) << text;
  std::string lint;
  EXPECT_EQ(::objmem::testing::RunCommand(
                "promtool check metrics < " + file + " 2>&1", lint),
            0)
      << lint;
}

}  // namespace
}  // namespace objmem::server
