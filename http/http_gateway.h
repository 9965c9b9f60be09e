#ifndef OBJMEM_HTTP_HTTP_GATEWAY_H_
#define OBJMEM_HTTP_HTTP_GATEWAY_H_

// The http room: objmem-server's HTTP front door beside gRPC, for people
// (the console) and for tools that cannot speak gRPC (the JSON API), and
// Prometheus's /metrics. It may use the proto room (it calls the gRPC
// service in-process), cloud and cloud_io (for uploaded files),
// cpp-httplib privately, and nlohmann-json, which json_mapping.h exposes
// (the bodies' mapping, public so that it is tested on its own).

#include <grpcpp/channel.h>

#include <chrono>
#include <functional>
#include <memory>
#include <string>
#include <thread>

#include "absl/status/statusor.h"
#include "http/cross_site_guard.h"
#include "http/json_api.h"
#include "objmem/transport_security.h"

namespace httplib {
class Server;
struct Request;
struct Response;
}  // namespace httplib

namespace objmem::http {

struct HttpOptions {
  // HOST:PORT; port 0 lets the OS choose (see HttpGateway::port()).
  std::string listen;
  // PEM files, as the gRPC port's, checked by the caller with
  // LoadTransportSecurity (plaintext only on loopback, readable files):
  // without a certificate the port speaks plaintext. With a client CA every
  // client must present a certificate it signed.
  TlsFiles tls;
  // Bodies above this are refused with 413 before they are read.
  size_t max_body_bytes = 4 << 20;
  // Each API call's deadline.
  std::chrono::milliseconds deadline{30'000};
  // Which Host names and foreign origins are accepted (CrossSiteGuard).
  CrossSiteOptions cross_site;
};

// Serves, until destroyed:
//   /              the console (http/console/, embedded), no token needed to
//                  load it; it asks for one when the API answers 401
//   /v1/...        JsonApi: the gRPC service over `channel`
//   /metrics       `metrics()` in Prometheus's text format
// Responses carry a Content-Security-Policy that lets the console load
// nothing from anywhere but this server. Every request passes the
// CrossSiteGuard first (421 for a foreign Host, 403 for a write a foreign
// page could send); no CORS is granted but to options.cross_site's origin.
class HttpGateway {
 public:
  // Also checks /metrics requests; null: no tokens.
  using Authorize = JsonApi::Authorize;

  // InvalidArgument for a malformed address, a certificate and key that
  // do not fit together or bad cross-site options (naming the field);
  // Unavailable when the port cannot be bound.
  static absl::StatusOr<std::unique_ptr<HttpGateway>> Start(
      const HttpOptions& options, std::shared_ptr<grpc::Channel> channel,
      std::function<std::string()> metrics, Authorize authorize);
  ~HttpGateway();
  HttpGateway(const HttpGateway&) = delete;
  HttpGateway& operator=(const HttpGateway&) = delete;

  int port() const { return port_; }
  // Stops accepting, finishes the requests in flight.
  void Stop();

 private:
  HttpGateway(std::unique_ptr<httplib::Server> server, JsonApi api,
              std::function<std::string()> metrics, Authorize authorize,
              size_t max_body_bytes);
  void Route();
  void Serve(const httplib::Request& request, std::string body,
             httplib::Response& response) const;

  std::unique_ptr<httplib::Server> server_;
  // Set once the port is bound, before the first request.
  std::unique_ptr<const CrossSiteGuard> guard_;
  const JsonApi api_;
  const std::function<std::string()> metrics_;
  const Authorize authorize_;
  const size_t max_body_bytes_;
  int port_ = 0;
  std::thread thread_;
};

}  // namespace objmem::http

#endif  // OBJMEM_HTTP_HTTP_GATEWAY_H_
