// The Prometheus endpoint of a real server, scraped over HTTP on loopback.
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include "absl/strings/str_cat.h"
#include "server/objmem_server.h"
#include "tests/server/server_test_support.h"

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
  options.data_dir = dir.path() + "/data";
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
  options.data_dir = dir.path() + "/data";
  options.metrics_listen = "0.0.0.0:0";
  absl::StatusOr<std::unique_ptr<server::ObjmemServer>> server =
      server::ObjmemServer::Start(options);
  ASSERT_FALSE(server.ok());
  EXPECT_EQ(server.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(server.status().message().find("loopback"), std::string::npos);
}

}  // namespace
}  // namespace objmem
