#include "http/http_gateway.h"

#include <httplib.h>
#include <spdlog/spdlog.h>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "http/console_assets.h"
#include "http/http_status.h"

namespace objmem::http {
namespace {

// Every request holds a thread while the service answers it, and browsers
// keep connections open: room for both.
constexpr size_t kThreads = 32;

// The console loads only what this server serves; nothing may frame it.
const char* const kContentSecurityPolicy =
    "default-src 'self'; img-src 'self' data:; frame-ancestors 'none'";

std::string_view ContentType(std::string_view path) {
  const auto ends_with = [&](std::string_view suffix) {
    return path.size() >= suffix.size() &&
           path.substr(path.size() - suffix.size()) == suffix;
  };
  if (ends_with(".html")) return "text/html; charset=utf-8";
  if (ends_with(".css")) return "text/css; charset=utf-8";
  if (ends_with(".js")) return "text/javascript; charset=utf-8";
  return "application/octet-stream";
}

// HOST:PORT → host (without IPv6 brackets) and port.
absl::Status SplitAddress(const std::string& address, std::string& host,
                          int& port) {
  const size_t colon = address.rfind(':');
  if (colon == std::string::npos || colon == 0 ||
      !absl::SimpleAtoi(address.substr(colon + 1), &port) || port < 0 ||
      port > 65535) {
    return absl::InvalidArgumentError(
        absl::StrCat(address, " is not HOST:PORT (port 0 to 65535)"));
  }
  host = address.substr(0, colon);
  if (host.size() > 2 && host.front() == '[' && host.back() == ']') {
    host = host.substr(1, host.size() - 2);
  }
  return absl::OkStatus();
}

// Plaintext, or TLS with the given PEM files.
absl::StatusOr<std::unique_ptr<httplib::Server>> NewServer(
    const HttpOptions& options) {
  if (options.tls.cert.empty()) return std::make_unique<httplib::Server>();
  auto server = std::make_unique<httplib::SSLServer>(
      options.tls.cert.c_str(), options.tls.key.c_str(),
      options.tls.client_ca.empty() ? nullptr : options.tls.client_ca.c_str());
  if (!server->is_valid()) {
    return absl::InvalidArgumentError(
        absl::StrCat("the TLS certificate ", options.tls.cert, " and key ",
                     options.tls.key, " cannot be used together"));
  }
  return server;
}

// 413: a body beyond the server's limit (RESOURCE_EXHAUSTED over gRPC).
absl::Status BodyTooLarge(size_t max_body_bytes) {
  return WithHttpStatus(absl::ResourceExhaustedError(absl::StrCat(
                            "the body exceeds the server's max_message_bytes (",
                            max_body_bytes, " bytes)")),
                        413);
}

void Reply(const ApiResponse& api, httplib::Response& response) {
  response.status = api.status;
  for (const auto& [name, value] : api.headers)
    response.set_header(name, value);
  response.set_content(api.body, api.content_type);
}

void ReplyError(const absl::Status& status, httplib::Response& response) {
  Reply(ErrorResponse(status), response);
}

}  // namespace

absl::StatusOr<std::unique_ptr<HttpGateway>> HttpGateway::Start(
    const HttpOptions& options, std::shared_ptr<grpc::Channel> channel,
    std::function<std::string()> metrics, Authorize authorize) {
  std::string host;
  int port = 0;
  if (absl::Status address = SplitAddress(options.listen, host, port);
      !address.ok()) {
    return address;
  }
  if (absl::Status cross_site =
          CrossSiteGuard::ValidateOptions(options.cross_site);
      !cross_site.ok()) {
    return cross_site;
  }
  absl::StatusOr<std::unique_ptr<httplib::Server>> server = NewServer(options);
  if (!server.ok()) return server.status();
  std::unique_ptr<HttpGateway> gateway(
      new HttpGateway(*std::move(server),
                      JsonApi(std::move(channel), options.deadline, authorize),
                      std::move(metrics), authorize, options.max_body_bytes));
  httplib::Server& http = *gateway->server_;
  http.new_task_queue = [] { return new httplib::ThreadPool(kThreads); };
  http.set_payload_max_length(options.max_body_bytes);
  http.set_read_timeout(std::chrono::seconds(10));
  http.set_write_timeout(std::chrono::seconds(10));
  http.set_keep_alive_timeout(5);
  // Answers go out at once: with Nagle's algorithm a small response waits
  // for the client's delayed ACK (40 ms on Linux).
  http.set_tcp_nodelay(true);
  http.set_default_headers({{"Content-Security-Policy", kContentSecurityPolicy},
                            {"X-Content-Type-Options", "nosniff"},
                            {"Cache-Control", "no-store"}});
  gateway->Route();
  gateway->port_ = port == 0 ? http.bind_to_any_port(host)
                             : (http.bind_to_port(host, port) ? port : -1);
  if (gateway->port_ <= 0) {
    return absl::UnavailableError(absl::StrCat(
        "cannot listen on ", options.listen, " for HTTP (address in use?)"));
  }
  gateway->guard_ = std::make_unique<const CrossSiteGuard>(
      host, gateway->port_, !options.tls.cert.empty(), options.cross_site);
  gateway->thread_ = std::thread([&http] { http.listen_after_bind(); });
  spdlog::info("HTTP console and API on {} (port {}, {})", options.listen,
               gateway->port_,
               options.tls.cert.empty() ? "plaintext: loopback only" : "TLS");
  return gateway;
}

HttpGateway::HttpGateway(std::unique_ptr<httplib::Server> server, JsonApi api,
                         std::function<std::string()> metrics,
                         Authorize authorize, size_t max_body_bytes)
    : server_(std::move(server)),
      api_(std::move(api)),
      metrics_(std::move(metrics)),
      authorize_(std::move(authorize)),
      max_body_bytes_(max_body_bytes) {}

void HttpGateway::Serve(const httplib::Request& request, std::string body,
                        httplib::Response& response) const {
  RequestSite site;
  site.method = request.method;
  site.host = request.get_header_value("Host");
  site.origin = request.get_header_value("Origin");
  site.referer = request.get_header_value("Referer");
  site.content_type = request.get_header_value("Content-Type");
  site.client_header =
      !request.get_header_value(std::string(kClientHeader).c_str()).empty();
  if (absl::Status refused = guard_->Check(site); !refused.ok()) {
    ReplyError(refused, response);
    return;
  }
  const bool preflight = request.method == "OPTIONS" &&
                         request.has_header("Access-Control-Request-Method");
  const auto cors = guard_->CorsHeaders(site.origin, preflight);
  for (const auto& [name, value] : cors) response.set_header(name, value);
  if (preflight && !cors.empty()) {
    response.status = 204;
    return;
  }
  const std::string& path = request.path;
  if (path.substr(0, 4) == "/v1/") {
    ApiRequest api;
    api.method = request.method;
    api.path = path;
    api.query.insert(request.params.begin(), request.params.end());
    api.authorization = request.get_header_value("Authorization");
    api.robot_id = request.get_header_value("X-Robot-Id");
    api.content_type = request.get_header_value("Content-Type");
    api.accept = request.get_header_value("Accept");
    api.body = std::move(body);
    Reply(api_.Handle(api), response);
    return;
  }
  if (request.method != "GET" && request.method != "HEAD") {
    ReplyError(MethodNotAllowed(request.method, path, "GET"), response);
    return;
  }
  if (path == "/metrics") {
    if (authorize_) {
      if (absl::Status allowed =
              authorize_(request.get_header_value("Authorization"));
          !allowed.ok()) {
        ReplyError(allowed, response);
        return;
      }
    }
    response.set_content(metrics_(), "text/plain; version=0.0.4");
    return;
  }
  const std::string file = path == "/" ? "/index.html" : path;
  for (const ConsoleAsset& asset : ConsoleAssets()) {
    if (asset.path == file) {
      response.set_content(std::string(asset.bytes),
                           std::string(ContentType(file)));
      return;
    }
  }
  ReplyError(absl::NotFoundError(
                 absl::StrCat("no such page: ", path,
                              " (the console is at /, the API under /v1/)")),
             response);
}

void HttpGateway::Route() {
  const auto serve = [this](const httplib::Request& request,
                            httplib::Response& response) {
    Serve(request, "", response);
  };
  // Bodies are read here, as sent: httplib would otherwise parse a body
  // sent as a form (curl --data-binary's default type) and cap it at 8 KiB.
  // A multipart form (curl -F file=@view.pcd) gives its first part.
  const auto serve_body = [this](const httplib::Request& request,
                                 httplib::Response& response,
                                 const httplib::ContentReader& read) {
    std::string body;
    const auto append = [&body](const char* data, size_t length) {
      body.append(data, length);
      return true;
    };
    int parts = 0;
    const bool complete =
        request.is_multipart_form_data()
            ? read(
                  [&parts](const httplib::MultipartFormData&) {
                    return ++parts == 1;
                  },
                  append)
            : read(append);
    if (!complete) {
      // httplib stops reading at the limit, or at a second file.
      uint64_t length = 0;
      const bool too_long =
          body.size() >= max_body_bytes_ ||
          (absl::SimpleAtoi(request.get_header_value("Content-Length"),
                            &length) &&
           length > max_body_bytes_);
      const absl::Status refused =
          too_long ? BodyTooLarge(max_body_bytes_)
          : parts > 1
              ? absl::InvalidArgumentError("send one file per request")
              : absl::InvalidArgumentError("the body could not be read whole");
      ReplyError(refused, response);
      return;
    }
    Serve(request, std::move(body), response);
  };
  httplib::Server& http = *server_;
  http.Get(".*", serve);
  http.Options(".*", serve);
  http.Post(".*", serve_body);
  http.Put(".*", serve_body);
  http.Patch(".*", serve_body);
  http.Delete(".*", serve_body);
  // What httplib refuses itself (a malformed request, a GET with a body
  // over the limit) gets the API's error body too.
  http.set_error_handler(httplib::Server::HandlerWithResponse(
      [max_body_bytes = max_body_bytes_](const httplib::Request&,
                                         httplib::Response& response) {
        if (!response.body.empty())
          return httplib::Server::HandlerResponse::Unhandled;
        const absl::Status status =
            response.status == 413
                ? BodyTooLarge(max_body_bytes)
                : WithHttpStatus(absl::InvalidArgumentError(absl::StrCat(
                                     "the request was refused (HTTP ",
                                     response.status, ")")),
                                 response.status);
        response.set_content(ErrorBody(status), "application/json");
        return httplib::Server::HandlerResponse::Handled;
      }));
  http.set_exception_handler([](const httplib::Request& request,
                                httplib::Response& response,
                                std::exception_ptr error) {
    std::string what = "unknown";
    try {
      std::rethrow_exception(error);
    } catch (const std::exception& e) {
      what = e.what();
    } catch (...) {
    }
    spdlog::error("HTTP {} {} failed: {}", request.method, request.path, what);
    ReplyError(absl::InternalError("the request failed inside the server"),
               response);
  });
}

void HttpGateway::Stop() {
  if (!thread_.joinable()) return;
  server_->stop();
  thread_.join();
}

HttpGateway::~HttpGateway() { Stop(); }

}  // namespace objmem::http
