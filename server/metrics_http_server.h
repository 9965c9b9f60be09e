#ifndef OBJMEM_SERVER_METRICS_HTTP_SERVER_H_
#define OBJMEM_SERVER_METRICS_HTTP_SERVER_H_

#include <atomic>
#include <functional>
#include <memory>
#include <string>
#include <thread>

#include "absl/status/statusor.h"

namespace objmem::server {

// A minimal HTTP/1.0 endpoint for Prometheus scrapes: GET /metrics answers
// 200 with `render()`; anything else 404. Loopback only (Debian 12 packages
// no prometheus-cpp, and nothing else needs more than this). One thread,
// one connection at a time, each bounded by a 2 s read timeout.
class MetricsHttpServer {
 public:
  // Listens on HOST:PORT, HOST being 127.x.y.z or localhost; port 0 picks
  // one. InvalidArgument for any other host or a malformed address;
  // Unavailable when the port cannot be bound.
  static absl::StatusOr<std::unique_ptr<MetricsHttpServer>> Start(
      const std::string& address, std::function<std::string()> render);
  ~MetricsHttpServer();
  MetricsHttpServer(const MetricsHttpServer&) = delete;
  MetricsHttpServer& operator=(const MetricsHttpServer&) = delete;

  int port() const { return port_; }

 private:
  MetricsHttpServer(int socket, int port, std::function<std::string()> render);
  void Serve();

  const int socket_;
  const int port_;
  const std::function<std::string()> render_;
  std::atomic<bool> stopping_{false};
  std::thread thread_;
};

}  // namespace objmem::server

#endif  // OBJMEM_SERVER_METRICS_HTTP_SERVER_H_
