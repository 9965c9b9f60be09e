#include "tests/fault_proxy.h"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/eventfd.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <deque>
#include <vector>

namespace objmem::testing {
namespace {

using Clock = std::chrono::steady_clock;

// Bytes read from one side and not yet written to the other, beyond which
// the proxy stops reading that side (as a real link's window would).
constexpr size_t kMaxQueued = 4 << 20;

void SetNonBlocking(int fd) {
  fcntl(fd, F_SETFL, fcntl(fd, F_GETFL) | O_NONBLOCK);
}

// Closes with a reset rather than a FIN.
void Reset(int fd) {
  if (fd < 0) return;
  linger abort{1, 0};
  setsockopt(fd, SOL_SOCKET, SO_LINGER, &abort, sizeof(abort));
  close(fd);
}

sockaddr_in Loopback(int port) {
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_port = htons(static_cast<uint16_t>(port));
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  return address;
}

}  // namespace

// Side 0 is the client, side 1 the upstream server; queue[s] holds what
// goes to side s.
struct FaultProxy::Connection {
  struct Chunk {
    Clock::time_point due;
    std::string bytes;
    size_t written = 0;
  };
  int fd[2] = {-1, -1};
  std::deque<Chunk> queue[2];
  size_t queued[2] = {0, 0};
  bool read_done[2] = {false, false};   // side s sent its FIN
  bool write_shut[2] = {false, false};  // FIN passed on to side s
  bool broken = false;
  int last_sender = 1;  // the side whose bytes came last (the server's)

  bool Finished() const { return broken || (write_shut[0] && write_shut[1]); }
};

std::unique_ptr<FaultProxy> FaultProxy::Start(int upstream_port,
                                              std::string& error) {
  std::unique_ptr<FaultProxy> proxy(new FaultProxy());
  proxy->upstream_port_ = upstream_port;
  proxy->listener_ = socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  sockaddr_in address = Loopback(0);
  socklen_t length = sizeof(address);
  if (proxy->listener_ < 0 ||
      bind(proxy->listener_, reinterpret_cast<sockaddr*>(&address),
           sizeof(address)) != 0 ||
      listen(proxy->listener_, 128) != 0 ||
      getsockname(proxy->listener_, reinterpret_cast<sockaddr*>(&address),
                  &length) != 0) {
    error = std::string("the fault proxy cannot listen on 127.0.0.1: ") +
            std::strerror(errno);
    return nullptr;
  }
  SetNonBlocking(proxy->listener_);
  proxy->port_ = ntohs(address.sin_port);
  proxy->wake_ = eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC);
  proxy->loop_ = std::thread([p = proxy.get()] { p->Run(); });
  return proxy;
}

FaultProxy::~FaultProxy() {
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  const uint64_t one = 1;
  [[maybe_unused]] ssize_t woke = write(wake_, &one, sizeof(one));
  loop_.join();
  close(listener_);
  close(wake_);
}

void FaultProxy::Pass() { Command(Mode::kPass, delay_); }
void FaultProxy::Stall() { Command(Mode::kStall, delay_); }
void FaultProxy::Cut() { Command(Mode::kCut, delay_); }
void FaultProxy::Delay(std::chrono::milliseconds round_trip) {
  std::unique_lock lock(mutex_);
  const Mode mode = mode_;
  lock.unlock();
  Command(mode, round_trip);
}

int FaultProxy::accepted() const {
  std::lock_guard lock(mutex_);
  return accepted_;
}

int FaultProxy::resets() const {
  std::lock_guard lock(mutex_);
  return resets_;
}

long FaultProxy::round_trips() const {
  std::lock_guard lock(mutex_);
  return round_trips_;
}

void FaultProxy::Command(Mode mode, std::chrono::milliseconds delay) {
  std::unique_lock lock(mutex_);
  mode_ = mode;
  delay_ = delay;
  const long command = ++command_;
  const uint64_t one = 1;
  [[maybe_unused]] ssize_t woke = write(wake_, &one, sizeof(one));
  applied_.wait(lock, [&] { return seen_ >= command; });
}

void FaultProxy::Run() {
  std::vector<std::unique_ptr<Connection>> connections;
  std::vector<pollfd> polled;
  // polled[i] for i >= 2 belongs to connections[owner[i]], side side[i].
  std::vector<size_t> owner;
  std::vector<int> side;
  char buffer[64 << 10];
  while (true) {
    Mode mode;
    Clock::duration half_trip;
    {
      std::lock_guard lock(mutex_);
      if (stopping_) break;
      mode = mode_;
      half_trip = delay_ / 2;
      if (seen_ != command_) {
        if (mode == Mode::kCut) {
          for (auto& connection : connections) {
            Reset(connection->fd[0]);
            Reset(connection->fd[1]);
            connection->fd[0] = connection->fd[1] = -1;
            connection->broken = true;
            ++resets_;
          }
        }
        seen_ = command_;
        applied_.notify_all();
      }
    }
    std::erase_if(connections, [](const std::unique_ptr<Connection>& c) {
      if (!c->Finished()) return false;
      if (c->fd[0] >= 0) close(c->fd[0]);
      if (c->fd[1] >= 0) close(c->fd[1]);
      return true;
    });

    const Clock::time_point now = Clock::now();
    Clock::time_point next_due = now + std::chrono::milliseconds(100);
    polled.assign({{wake_, POLLIN, 0}, {listener_, POLLIN, 0}});
    owner.assign(2, 0);
    side.assign(2, 0);
    for (size_t c = 0; c < connections.size(); ++c) {
      Connection& connection = *connections[c];
      for (int s = 0; s < 2; ++s) {
        short events = 0;
        if (mode == Mode::kPass) {
          if (!connection.read_done[s] &&
              connection.queued[1 - s] < kMaxQueued) {
            events |= POLLIN;
          }
          if (!connection.queue[s].empty()) {
            const Clock::time_point due = connection.queue[s].front().due;
            if (due <= now) {
              events |= POLLOUT;
            } else {
              next_due = std::min(next_due, due);
            }
          }
        }
        polled.push_back({connection.fd[s], events, 0});
        owner.push_back(c);
        side.push_back(s);
      }
    }
    const auto wait =
        std::chrono::duration_cast<std::chrono::milliseconds>(next_due - now);
    poll(polled.data(), polled.size(),
         static_cast<int>(std::max<int64_t>(1, wait.count())));

    if (polled[0].revents & POLLIN) {
      uint64_t count;
      [[maybe_unused]] ssize_t drained = read(wake_, &count, sizeof(count));
    }
    if (polled[1].revents & POLLIN) {
      while (true) {
        const int client =
            accept4(listener_, nullptr, nullptr, SOCK_NONBLOCK | SOCK_CLOEXEC);
        if (client < 0) break;
        {
          std::lock_guard lock(mutex_);
          ++accepted_;
          if (mode_ == Mode::kCut) {
            ++resets_;
            Reset(client);
            continue;
          }
        }
        const int upstream = socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
        const sockaddr_in address = Loopback(upstream_port_);
        if (upstream < 0 ||
            connect(upstream, reinterpret_cast<const sockaddr*>(&address),
                    sizeof(address)) != 0) {
          Reset(client);
          if (upstream >= 0) close(upstream);
          continue;
        }
        SetNonBlocking(upstream);
        const int one = 1;
        setsockopt(client, IPPROTO_TCP, TCP_NODELAY, &one, sizeof(one));
        setsockopt(upstream, IPPROTO_TCP, TCP_NODELAY, &one, sizeof(one));
        auto connection = std::make_unique<Connection>();
        connection->fd[0] = client;
        connection->fd[1] = upstream;
        connections.push_back(std::move(connection));
      }
    }
    const Clock::time_point after = Clock::now();
    for (size_t i = 2; i < polled.size(); ++i) {
      Connection& connection = *connections[owner[i]];
      const int s = side[i];
      if (connection.broken) continue;
      if (polled[i].revents & (POLLIN | POLLHUP | POLLERR)) {
        const ssize_t n = read(connection.fd[s], buffer, sizeof(buffer));
        if (n > 0) {
          if (s == 0 && connection.last_sender == 1) {
            std::lock_guard lock(mutex_);
            ++round_trips_;
          }
          connection.last_sender = s;
          connection.queue[1 - s].push_back(
              {after + half_trip, std::string(buffer, n)});
          connection.queued[1 - s] += n;
        } else if (n == 0) {
          connection.read_done[s] = true;
        } else if (errno != EAGAIN && errno != EINTR) {
          connection.broken = true;  // a reset: pass it on
          Reset(connection.fd[0]);
          Reset(connection.fd[1]);
          connection.fd[0] = connection.fd[1] = -1;
          continue;
        }
      }
      if (polled[i].revents & POLLOUT) {
        while (!connection.queue[s].empty() &&
               connection.queue[s].front().due <= after) {
          Connection::Chunk& chunk = connection.queue[s].front();
          const ssize_t n =
              send(connection.fd[s], chunk.bytes.data() + chunk.written,
                   chunk.bytes.size() - chunk.written, MSG_NOSIGNAL);
          if (n < 0) {
            if (errno != EAGAIN && errno != EINTR) connection.broken = true;
            break;
          }
          chunk.written += n;
          connection.queued[s] -= n;
          if (chunk.written < chunk.bytes.size()) break;
          connection.queue[s].pop_front();
        }
      }
    }
    // A FIN passes once everything before it has.
    for (auto& connection : connections) {
      for (int s = 0; s < 2; ++s) {
        if (!connection->broken && connection->read_done[1 - s] &&
            connection->queue[s].empty() && !connection->write_shut[s]) {
          shutdown(connection->fd[s], SHUT_WR);
          connection->write_shut[s] = true;
        }
      }
    }
  }
  for (auto& connection : connections) {
    if (connection->fd[0] >= 0) Reset(connection->fd[0]);
    if (connection->fd[1] >= 0) Reset(connection->fd[1]);
  }
}

}  // namespace objmem::testing
