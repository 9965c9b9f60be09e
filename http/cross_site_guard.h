#ifndef OBJMEM_HTTP_CROSS_SITE_GUARD_H_
#define OBJMEM_HTTP_CROSS_SITE_GUARD_H_

#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"

namespace objmem::http {

// The header the console and the documented HTTP clients send with every
// request (any non-empty value): a page of another origin cannot add it
// without a CORS preflight, which this server refuses unless
// --http-cors-origin grants one.
inline constexpr std::string_view kClientHeader = "X-Objmem-Client";

struct CrossSiteOptions {
  // Names (optionally NAME:PORT) a request's Host may carry besides the
  // listen address and the loopback names (--http-allowed-hosts): the
  // names robots and people reach this server by.
  std::vector<std::string> allowed_hosts;
  // The one foreign origin ("https://dashboard.example:8443") granted CORS
  // (--http-cors-origin); empty: none.
  std::string cors_origin;
};

// What a request says about where it comes from.
struct RequestSite {
  std::string method;
  std::string host;            // the Host header
  std::string origin;          // Origin, or empty
  std::string referer;         // Referer, or empty
  std::string content_type;    // Content-Type, or empty
  bool client_header = false;  // X-Objmem-Client given, non-empty
};

// The HTTP front door's defence against web pages, as Jupyter's, Django's
// and Grafana's: a page on another origin that the operator opens while the
// console runs, and a page whose name was re-pointed at this server (DNS
// rebinding), can neither read the API nor write to the memory.
//   - Every request's Host must name this server: the listen address, a
//     loopback name (localhost, 127.0.0.1, [::1]) or an allowed host, with
//     the bound port. Else 421 naming the header (a rebound name).
//   - POST, PUT, PATCH and DELETE with an Origin (or, without one, a
//     Referer) must come from this server's own origin or the CORS origin.
//     Else 403 naming the origin.
//   - A POST must carry X-Objmem-Client, or a Content-Type no HTML form and
//     no `no-cors` fetch can send (application/octet-stream,
//     application/json, ...). Else 403: text/plain, form-encoded and
//     multipart bodies, or none, are what a foreign page can send blind.
// Immutable after construction; thread-safe.
class CrossSiteGuard {
 public:
  // `listen_host` as configured (a wildcard address allows no name of its
  // own), the bound `port`, and whether the port speaks TLS.
  CrossSiteGuard(std::string listen_host, int port, bool tls,
                 CrossSiteOptions options);

  // OK, or the refusal as a status carrying its HTTP code (WithHttpStatus).
  absl::Status Check(const RequestSite& request) const;

  // The CORS headers for a request from `origin`: none unless it is the
  // configured CORS origin. With `preflight`, the methods and headers it
  // may use as well.
  std::vector<std::pair<std::string, std::string>> CorsHeaders(
      std::string_view origin, bool preflight) const;

  // InvalidArgument naming the flag for an allowed host or a CORS origin
  // that is not a name or an origin.
  static absl::Status ValidateOptions(const CrossSiteOptions& options);

 private:
  // Whether `authority` (HOST[:PORT]) names this server.
  bool IsOwnAuthority(std::string_view authority, int default_port) const;
  // Whether `origin` (scheme://authority) is this server's own or the CORS
  // origin.
  bool IsAllowedOrigin(std::string_view origin) const;

  const std::string listen_host_;
  const int port_;
  const bool tls_;
  const CrossSiteOptions options_;
};

}  // namespace objmem::http

#endif  // OBJMEM_HTTP_CROSS_SITE_GUARD_H_
