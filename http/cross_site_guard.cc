#include "http/cross_site_guard.h"

#include <algorithm>
#include <optional>
#include <string>

#include "absl/strings/ascii.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "http/http_status.h"
#include "objmem/loopback_address.h"

namespace objmem::http {
namespace {

std::string Lower(std::string_view text) {
  std::string lower(text);
  absl::AsciiStrToLower(&lower);
  return lower;
}

// A Host header's or an origin's HOST[:PORT]: the host in lower case,
// without IPv6's brackets, and the port.
struct Authority {
  std::string host;
  int port = 0;
};

// HOST[:PORT] (HOST may be [IPv6]), the port `default_port` when it has
// none; nullopt when malformed.
std::optional<Authority> ParseAuthority(std::string_view authority,
                                        int default_port) {
  Authority parsed{"", default_port};
  std::string_view rest = authority;
  if (!rest.empty() && rest.front() == '[') {
    const size_t close = rest.find(']');
    if (close == std::string_view::npos) return std::nullopt;
    parsed.host = std::string(rest.substr(1, close - 1));
    rest.remove_prefix(close + 1);
    if (!rest.empty()) {
      if (rest.front() != ':') return std::nullopt;
      rest.remove_prefix(1);
      if (!absl::SimpleAtoi(std::string(rest), &parsed.port)) {
        return std::nullopt;
      }
    }
  } else {
    const size_t colon = rest.rfind(':');
    if (colon != std::string_view::npos) {
      if (rest.find(':') != colon) return std::nullopt;  // bare IPv6
      if (!absl::SimpleAtoi(std::string(rest.substr(colon + 1)),
                            &parsed.port)) {
        return std::nullopt;
      }
      rest = rest.substr(0, colon);
    }
    parsed.host = std::string(rest);
  }
  absl::AsciiStrToLower(&parsed.host);
  if (parsed.host.empty() || parsed.port <= 0 || parsed.port > 65535) {
    return std::nullopt;
  }
  return parsed;
}

// The content types a plain HTML form or a no-cors fetch sends without a
// preflight (the Fetch standard's CORS-safelisted Content-Type values), or
// none.
bool IsBlindContentType(std::string_view content_type) {
  const std::string type(absl::StripAsciiWhitespace(
      Lower(content_type.substr(0, content_type.find(';')))));
  return type.empty() || type == "text/plain" ||
         type == "application/x-www-form-urlencoded" ||
         type == "multipart/form-data";
}

bool IsUnsafe(std::string_view method) {
  return method == "POST" || method == "PUT" || method == "PATCH" ||
         method == "DELETE";
}

// The scheme://authority part of a URL, or "".
std::string_view OriginOf(std::string_view url) {
  const size_t scheme = url.find("://");
  if (scheme == std::string_view::npos) return {};
  const size_t end = url.find_first_of("/?#", scheme + 3);
  return url.substr(0, end);
}

}  // namespace

CrossSiteGuard::CrossSiteGuard(std::string listen_host, int port, bool tls,
                               CrossSiteOptions options)
    : listen_host_(Lower(listen_host)),
      port_(port),
      tls_(tls),
      options_(std::move(options)) {}

absl::Status CrossSiteGuard::ValidateOptions(const CrossSiteOptions& options) {
  for (const std::string& name : options.allowed_hosts) {
    if (name.find_first_of("/ ") != std::string::npos ||
        !ParseAuthority(name, 1)) {
      return absl::InvalidArgumentError(absl::StrCat(
          "http_allowed_hosts has '", name.substr(0, 80),
          "'; each must be a host name or address, optionally with :PORT"));
    }
  }
  if (!options.cors_origin.empty()) {
    const std::string_view origin = OriginOf(options.cors_origin);
    const size_t scheme = options.cors_origin.find("://");
    if (origin != options.cors_origin ||
        (options.cors_origin.substr(0, scheme) != "http" &&
         options.cors_origin.substr(0, scheme) != "https") ||
        !ParseAuthority(options.cors_origin.substr(scheme + 3), 1)) {
      return absl::InvalidArgumentError(absl::StrCat(
          "http_cors_origin is '", options.cors_origin.substr(0, 80),
          "'; it must be an origin: http(s)://HOST[:PORT], no path"));
    }
  }
  return absl::OkStatus();
}

bool CrossSiteGuard::IsOwnAuthority(std::string_view authority,
                                    int default_port) const {
  const std::optional<Authority> asked =
      ParseAuthority(authority, default_port);
  if (!asked) return false;
  for (const std::string& allowed : options_.allowed_hosts) {
    const std::optional<Authority> name = ParseAuthority(allowed, port_);
    if (name && name->host == asked->host && name->port == asked->port) {
      return true;
    }
  }
  if (asked->port != port_) return false;
  if (IsLoopbackHost(asked->host)) return true;
  std::string listen = listen_host_;
  if (listen.size() > 2 && listen.front() == '[') {
    listen = listen.substr(1, listen.size() - 2);
  }
  return !IsWildcardHost(listen) && asked->host == listen;
}

bool CrossSiteGuard::IsAllowedOrigin(std::string_view origin) const {
  if (!options_.cors_origin.empty() &&
      Lower(origin) == Lower(options_.cors_origin)) {
    return true;
  }
  const std::string_view scheme = tls_ ? "https://" : "http://";
  if (origin.substr(0, scheme.size()) != scheme) return false;
  return IsOwnAuthority(origin.substr(scheme.size()), tls_ ? 443 : 80);
}

absl::Status CrossSiteGuard::Check(const RequestSite& request) const {
  if (!IsOwnAuthority(request.host, tls_ ? 443 : 80)) {
    std::vector<std::string> names = {absl::StrCat("localhost:", port_),
                                      absl::StrCat("127.0.0.1:", port_),
                                      absl::StrCat("[::1]:", port_)};
    if (!IsWildcardHost(listen_host_)) {
      names.insert(names.begin(), absl::StrCat(listen_host_, ":", port_));
    }
    return WithHttpStatus(
        absl::PermissionDeniedError(absl::StrCat(
            "header Host is '", request.host.substr(0, 80),
            "', which is not this server's name (", absl::StrJoin(names, ", "),
            ", or one of --http-allowed-hosts); a page whose name points "
            "at this server is refused")),
        421);
  }
  if (!IsUnsafe(request.method)) return absl::OkStatus();
  const std::string_view claimed = !request.origin.empty()
                                       ? std::string_view(request.origin)
                                       : OriginOf(request.referer);
  const char* const header = !request.origin.empty() ? "Origin" : "Referer";
  if ((!request.origin.empty() || !request.referer.empty()) &&
      !IsAllowedOrigin(claimed)) {
    return WithHttpStatus(
        absl::PermissionDeniedError(absl::StrCat(
            "header ", header, " is '", std::string(claimed.substr(0, 120)),
            "', which is not this server's origin (",
            tls_ ? "https://" : "http://", request.host,
            options_.cors_origin.empty()
                ? ""
                : absl::StrCat(", or --http-cors-origin ",
                               options_.cors_origin),
            "); a page of another site may not change the memory")),
        403);
  }
  if (request.method == "POST" && !request.client_header &&
      IsBlindContentType(request.content_type)) {
    return WithHttpStatus(
        absl::PermissionDeniedError(absl::StrCat(
            "a POST needs header ", std::string(kClientHeader),
            " (any value) or a Content-Type such as application/octet-stream "
            "or application/json; Content-Type '",
            request.content_type.substr(0, 80),
            "' is what any web page can send, so it is refused")),
        403);
  }
  return absl::OkStatus();
}

std::vector<std::pair<std::string, std::string>> CrossSiteGuard::CorsHeaders(
    std::string_view origin, bool preflight) const {
  if (options_.cors_origin.empty() ||
      Lower(origin) != Lower(options_.cors_origin)) {
    return {};
  }
  std::vector<std::pair<std::string, std::string>> headers = {
      {"Access-Control-Allow-Origin", options_.cors_origin},
      {"Vary", "Origin"}};
  if (preflight) {
    headers.emplace_back("Access-Control-Allow-Methods", "GET, POST, DELETE");
    headers.emplace_back(
        "Access-Control-Allow-Headers",
        absl::StrCat("Authorization, Content-Type, X-Robot-Id, ",
                     std::string(kClientHeader)));
    headers.emplace_back("Access-Control-Max-Age", "600");
  }
  return headers;
}

}  // namespace objmem::http
