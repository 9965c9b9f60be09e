// The fault proxy the network fault tests stand on, against a real TCP echo
// server on loopback: it passes bytes both ways (a large burst and its small
// tail at once), delays each round trip by what it is told, stalls while
// still accepting, and cuts with a reset, refusing until told to pass.
#include "tests/fault_proxy.h"

#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <chrono>
#include <string>
#include <thread>
#include <vector>

namespace objmem::testing {
namespace {

using std::chrono::milliseconds;
using Clock = std::chrono::steady_clock;

int ConnectTo(int port) {
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_port = htons(static_cast<uint16_t>(port));
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (connect(fd, reinterpret_cast<sockaddr*>(&address), sizeof(address)) !=
      0) {
    close(fd);
    return -1;
  }
  return fd;
}

// Echoes every connection's bytes back until the peer closes, in whole
// messages of `message_size` bytes: with more than one, the answer waits
// until the message is complete, as a server waits for its request.
class EchoServer {
 public:
  explicit EchoServer(size_t message_size = 1) {
    listener_ = socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in address{};
    address.sin_family = AF_INET;
    address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    socklen_t length = sizeof(address);
    bind(listener_, reinterpret_cast<sockaddr*>(&address), sizeof(address));
    listen(listener_, 16);
    getsockname(listener_, reinterpret_cast<sockaddr*>(&address), &length);
    port_ = ntohs(address.sin_port);
    thread_ = std::thread([this, message_size] {
      while (true) {
        const int client = accept(listener_, nullptr, nullptr);
        if (client < 0) return;
        echoes_.emplace_back([client, message_size] {
          char buffer[16 << 10];
          std::string pending;
          ssize_t n;
          while ((n = read(client, buffer, sizeof(buffer))) > 0) {
            pending.append(buffer, n);
            const size_t whole = pending.size() / message_size * message_size;
            for (size_t sent = 0; sent < whole;) {
              const ssize_t m =
                  write(client, pending.data() + sent, whole - sent);
              if (m <= 0) break;
              sent += m;
            }
            pending.erase(0, whole);
          }
          close(client);
        });
      }
    });
  }
  ~EchoServer() {
    shutdown(listener_, SHUT_RDWR);
    close(listener_);
    thread_.join();
    for (std::thread& echo : echoes_) echo.join();
  }
  int port() const { return port_; }

 private:
  int listener_ = -1;
  int port_ = 0;
  std::thread thread_;
  std::vector<std::thread> echoes_;
};

// Reads `size` bytes within `timeout`; what came, and errno of a failure.
std::string ReadFor(int fd, size_t size, milliseconds timeout, int* error) {
  std::string data;
  *error = 0;
  const Clock::time_point end = Clock::now() + timeout;
  char buffer[64 << 10];
  while (data.size() < size) {
    const auto left =
        std::chrono::duration_cast<milliseconds>(end - Clock::now()).count();
    if (left <= 0) break;
    pollfd ready{fd, POLLIN, 0};
    if (poll(&ready, 1, static_cast<int>(left)) <= 0) break;
    const ssize_t n = read(fd, buffer, sizeof(buffer));
    if (n <= 0) {
      *error = n == 0 ? -1 : errno;  // -1: closed
      break;
    }
    data.append(buffer, n);
  }
  return data;
}

void WriteAll(int fd, const std::string& data) {
  for (size_t sent = 0; sent < data.size();) {
    const ssize_t n = write(fd, data.data() + sent, data.size() - sent);
    ASSERT_GT(n, 0);
    sent += n;
  }
}

struct Proxied {
  EchoServer echo;
  std::unique_ptr<FaultProxy> proxy;
  explicit Proxied(size_t message_size = 1) : echo(message_size) {
    std::string error;
    proxy = FaultProxy::Start(echo.port(), error);
    EXPECT_NE(proxy, nullptr) << error;
  }
};

TEST(FaultProxyTest, PassesABurstAndItsTailAtOnce) {
  Proxied link;
  const int fd = ConnectTo(link.proxy->port());
  ASSERT_GE(fd, 0);
  std::string burst(300 << 10, 'x');
  for (size_t i = 0; i < burst.size(); ++i) burst[i] = static_cast<char>(i);
  burst += "tail";
  std::thread writer([&] { WriteAll(fd, burst); });
  // The tail arrives with nothing sent after it: a proxy that held bytes
  // back until more came would leave the read short at its deadline. (How
  // fast is the benchmarks' business, not this test's.)
  int error = 0;
  const std::string echoed =
      ReadFor(fd, burst.size(), milliseconds(5000), &error);
  writer.join();
  EXPECT_EQ(error, 0);
  EXPECT_EQ(echoed, burst);
  // And a small exchange after it, alone.
  WriteAll(fd, "ping");
  EXPECT_EQ(ReadFor(fd, 4, milliseconds(2000), &error), "ping");
  EXPECT_EQ(error, 0);
  close(fd);
  EXPECT_EQ(link.proxy->accepted(), 1);
}

// A round trip is counted when the client speaks after its server did: a
// pipelined burst is one, each ping-pong one more. The echo answers whole
// 4-byte messages, so the two halves of the first are both sent before any
// answer can come back, however the threads are scheduled.
TEST(FaultProxyTest, CountsRoundTrips) {
  Proxied link(4);
  const int fd = ConnectTo(link.proxy->port());
  ASSERT_GE(fd, 0);
  int error = 0;
  WriteAll(fd, "ab");
  WriteAll(fd, "cd");  // before any answer: the same round trip
  EXPECT_EQ(ReadFor(fd, 4, milliseconds(2000), &error), "abcd");
  EXPECT_EQ(link.proxy->round_trips(), 1);
  for (int i = 0; i < 3; ++i) {
    WriteAll(fd, "ping");
    EXPECT_EQ(ReadFor(fd, 4, milliseconds(2000), &error), "ping");
  }
  EXPECT_EQ(link.proxy->round_trips(), 4);
  close(fd);
}

TEST(FaultProxyTest, DelaysEachRoundTripByWhatItIsTold) {
  Proxied link;
  link.proxy->Delay(milliseconds(100));
  const int fd = ConnectTo(link.proxy->port());
  ASSERT_GE(fd, 0);
  for (int i = 0; i < 3; ++i) {
    const Clock::time_point start = Clock::now();
    WriteAll(fd, "ping");
    int error = 0;
    EXPECT_EQ(ReadFor(fd, 4, milliseconds(2000), &error), "ping");
    // At least the delay told: the proxy's guarantee. (An upper bound is
    // this machine's load, not the proxy's behaviour.)
    EXPECT_GE(Clock::now() - start, milliseconds(100));
  }
  // Told 0, it delays no more: the exchange ends before the old delay
  // could have passed.
  link.proxy->Delay(milliseconds(0));
  const Clock::time_point start = Clock::now();
  WriteAll(fd, "pong");
  int error = 0;
  EXPECT_EQ(ReadFor(fd, 4, milliseconds(2000), &error), "pong");
  EXPECT_LT(Clock::now() - start, milliseconds(100));
  close(fd);
}

TEST(FaultProxyTest, AStallAcceptsButForwardsNothingUntilPass) {
  Proxied link;
  const int open = ConnectTo(link.proxy->port());
  ASSERT_GE(open, 0);
  link.proxy->Stall();
  // Sent on an open connection and on a new one: the kernel takes it, and
  // nothing comes back.
  WriteAll(open, "held");
  const int fresh = ConnectTo(link.proxy->port());
  ASSERT_GE(fresh, 0) << "a stalled link still accepts";
  WriteAll(fresh, "also");
  int error = 0;
  EXPECT_EQ(ReadFor(open, 4, milliseconds(500), &error), "");
  EXPECT_EQ(error, 0) << "no reset, no close: half-open";
  EXPECT_EQ(ReadFor(fresh, 4, milliseconds(100), &error), "");
  link.proxy->Pass();
  EXPECT_EQ(ReadFor(open, 4, milliseconds(2000), &error), "held");
  EXPECT_EQ(ReadFor(fresh, 4, milliseconds(2000), &error), "also");
  close(open);
  close(fresh);
}

TEST(FaultProxyTest, ACutResetsAndRefusesUntilPass) {
  Proxied link;
  const int open = ConnectTo(link.proxy->port());
  ASSERT_GE(open, 0);
  WriteAll(open, "ping");
  int error = 0;
  EXPECT_EQ(ReadFor(open, 4, milliseconds(2000), &error), "ping");
  link.proxy->Cut();
  EXPECT_EQ(ReadFor(open, 1, milliseconds(2000), &error), "");
  EXPECT_EQ(error, ECONNRESET);
  // While cut, a new connection is reset at once.
  const int refused = ConnectTo(link.proxy->port());
  if (refused >= 0) {
    EXPECT_EQ(ReadFor(refused, 1, milliseconds(2000), &error), "");
    EXPECT_EQ(error, ECONNRESET);
    close(refused);
  }
  link.proxy->Pass();
  const int healed = ConnectTo(link.proxy->port());
  ASSERT_GE(healed, 0);
  WriteAll(healed, "back");
  EXPECT_EQ(ReadFor(healed, 4, milliseconds(2000), &error), "back");
  EXPECT_EQ(link.proxy->resets(), 2);
  close(open);
  close(healed);
}

}  // namespace
}  // namespace objmem::testing
