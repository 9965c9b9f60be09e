// libFuzzer over the HTTP front door's request path without the network:
// arbitrary bytes → method, path, query, content type and body → JsonApi
// (routing, query checks, the JSON and file parsers) → the gRPC service of
// a real server (SQLite in a temporary folder) over its in-process channel.
// A crash, or an answer that is not a status with a JSON body, is a bug.
//
// The server has one admin token (--admin-token-file), which every request
// carries but those with bit 5 of byte 0, so that the token routes are
// reached and a call without a token is refused.
//
// Input: byte 0 picks the method and the content type (bits 0–3); with bit
// 4 the first line is the request's site, "HOST\tORIGIN\tREFERER\tCLIENT",
// checked by a CrossSiteGuard first (as HttpGateway does; a refusal must be
// a JSON error too); then the path up to the next '\n', the query
// ("a=1&b=2") up to the next '\n', and the body.
#include <google/protobuf/stubs/logging.h>
#include <spdlog/spdlog.h>
#include <stdlib.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>

#include "http/cross_site_guard.h"
#include "http/json_api.h"
#include "server/objmem_server.h"

namespace {

// "Bearer " and the server's admin token.
std::string& AdminAuthorization() {
  static std::string authorization;
  return authorization;
}

objmem::http::JsonApi& Api() {
  static objmem::http::JsonApi* api = [] {
    char folder[] = "/tmp/objmem-http-fuzz-XXXXXX";
    objmem::server::ServerOptions options;
    options.listen = "127.0.0.1:0";
    options.storage.data_dir = mkdtemp(folder);
    options.admin_token_file = options.storage.data_dir + "/admin-token";
    options.limits.max_points = 20'000;
    auto server = objmem::server::ObjmemServer::Start(options);
    if (!server.ok() || !(*server)->WaitUntilLoaded().ok()) std::abort();
    std::ifstream token_file(options.admin_token_file);
    std::string token;
    if (!std::getline(token_file, token)) std::abort();
    AdminAuthorization() = "Bearer " + token;
    // Kept for the whole run in a static, so LeakSanitizer sees it held.
    static objmem::server::ObjmemServer* running = server->release();
    return new objmem::http::JsonApi(running->InProcessChannel(),
                                     std::chrono::seconds(10), nullptr);
  }();
  return *api;
}

std::string_view Line(std::string_view& input) {
  const size_t end = input.find('\n');
  std::string_view line = input.substr(0, end);
  input.remove_prefix(end == std::string_view::npos ? input.size() : end + 1);
  return line;
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  google::protobuf::SetLogHandler(nullptr);
  spdlog::set_level(spdlog::level::off);
  Api();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  static const char* const kMethods[] = {"GET", "POST", "DELETE", "PUT"};
  static const char* const kTypes[] = {"", "application/json",
                                       "application/octet-stream",
                                       "application/x-www-form-urlencoded"};
  objmem::http::ApiRequest request;
  request.method = kMethods[data[0] & 3];
  request.content_type = kTypes[(data[0] >> 2) & 3];
  std::string_view input(reinterpret_cast<const char*>(data) + 1, size - 1);
  if (data[0] & 0x10) {
    static const objmem::http::CrossSiteGuard guard(
        "127.0.0.1", 8080, false,
        {.allowed_hosts = {"robot-base.local"},
         .cors_origin = "https://dashboard.example"});
    std::string_view line = Line(input);
    std::string fields[4];
    for (std::string& field : fields) {
      const size_t tab = line.find('\t');
      field = std::string(line.substr(0, tab));
      line.remove_prefix(tab == std::string_view::npos ? line.size() : tab + 1);
    }
    objmem::http::RequestSite site;
    site.method = request.method;
    site.host = fields[0];
    site.origin = fields[1];
    site.referer = fields[2];
    site.client_header = !fields[3].empty();
    site.content_type = request.content_type;
    const absl::Status refused = guard.Check(site);
    (void)guard.CorsHeaders(site.origin, true);
    if (!refused.ok()) {
      const objmem::http::ApiResponse response =
          objmem::http::ErrorResponse(refused);
      if (response.status < 400 || response.status > 499) std::abort();
      if (nlohmann::json::parse(response.body, nullptr, false).is_discarded()) {
        std::abort();
      }
      return 0;
    }
  }
  request.path = std::string(Line(input));
  // Revoking the run's own admin would refuse every later input at the
  // door, which is tested, and leave the rest of the run nothing to reach.
  if (request.method == "DELETE" && request.path == "/v1/tokens/admin") {
    return 0;
  }
  std::string_view query = Line(input);
  while (!query.empty()) {
    const size_t amp = query.find('&');
    std::string_view pair = query.substr(0, amp);
    query.remove_prefix(amp == std::string_view::npos ? query.size() : amp + 1);
    const size_t equals = pair.find('=');
    request.query.emplace(std::string(pair.substr(0, equals)),
                          equals == std::string_view::npos
                              ? ""
                              : std::string(pair.substr(equals + 1)));
  }
  request.body = std::string(input);
  if (!(data[0] & 0x20)) request.authorization = AdminAuthorization();
  const objmem::http::ApiResponse response = Api().Handle(request);
  if (response.status < 200 || response.status > 599) std::abort();
  const nlohmann::json body =
      nlohmann::json::parse(response.body, nullptr, false);
  if (body.is_discarded()) std::abort();
  if (response.status >= 400 && !body.contains("error")) std::abort();
  return 0;
}
