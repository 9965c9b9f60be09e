#include "http/cross_site_guard.h"

#include <gtest/gtest.h>

#include "http/http_status.h"

namespace objmem::http {
namespace {

RequestSite Site(std::string method, std::string host, std::string origin = "",
                 std::string content_type = "application/octet-stream",
                 bool client_header = false, std::string referer = "") {
  RequestSite site;
  site.method = std::move(method);
  site.host = std::move(host);
  site.origin = std::move(origin);
  site.content_type = std::move(content_type);
  site.client_header = client_header;
  site.referer = std::move(referer);
  return site;
}

CrossSiteOptions Hosts(std::vector<std::string> hosts) {
  CrossSiteOptions options;
  options.allowed_hosts = std::move(hosts);
  return options;
}

CrossSiteOptions Cors(std::string origin) {
  CrossSiteOptions options;
  options.cors_origin = std::move(origin);
  return options;
}

int Code(const absl::Status& status) {
  return status.ok() ? 200 : HttpStatusOf(status);
}

TEST(CrossSiteGuardTest, OnlyThisServersNamesAreAnswered) {
  const CrossSiteGuard guard("127.0.0.1", 8080, false, {});
  for (const char* host : {"127.0.0.1:8080", "127.0.0.2:8080", "localhost:8080",
                           "LOCALHOST:8080", "[::1]:8080"}) {
    EXPECT_EQ(Code(guard.Check(Site("GET", host))), 200) << host;
  }
  for (const char* host :
       {"evil.example:8080", "evil.example", "127.0.0.1:8081", "127.0.0.1", "",
        "localhost.evil.example:8080", "[::1", "127.0.0.1:8080:1"}) {
    const absl::Status refused = guard.Check(Site("GET", host));
    EXPECT_EQ(Code(refused), 421) << host;
    EXPECT_NE(refused.message().find("header Host"), std::string::npos);
  }
  // A wildcard listen address has no name of its own: only loopback and
  // the allowed hosts.
  const CrossSiteGuard wildcard("0.0.0.0", 8080, false,
                                Hosts({"robot-base.local", "10.0.0.5:9000"}));
  EXPECT_EQ(Code(wildcard.Check(Site("GET", "0.0.0.0:8080"))), 421);
  EXPECT_EQ(Code(wildcard.Check(Site("GET", "robot-base.local:8080"))), 200);
  EXPECT_EQ(Code(wildcard.Check(Site("GET", "10.0.0.5:9000"))), 200);
  EXPECT_EQ(Code(wildcard.Check(Site("GET", "10.0.0.5:8080"))), 421);
  // Every spelling of the IPv6 wildcard alike.
  for (const char* any : {"::", "[::]"}) {
    const CrossSiteGuard v6(any, 8080, false, {});
    EXPECT_EQ(Code(v6.Check(Site("GET", "[::]:8080"))), 421) << any;
    EXPECT_EQ(Code(v6.Check(Site("GET", "[::1]:8080"))), 200) << any;
  }
  // TLS on 443: a Host without a port means 443.
  const CrossSiteGuard tls("memory.example", 443, true, {});
  EXPECT_EQ(Code(tls.Check(Site("GET", "memory.example"))), 200);
  EXPECT_EQ(Code(tls.Check(Site("GET", "memory.example:443"))), 200);
}

TEST(CrossSiteGuardTest, WritesFromAnotherOriginAreRefused) {
  const CrossSiteGuard guard("127.0.0.1", 8080, false, {});
  const std::string host = "127.0.0.1:8080";
  EXPECT_EQ(Code(guard.Check(Site("POST", host, "http://127.0.0.1:8080"))),
            200);
  EXPECT_EQ(Code(guard.Check(Site("POST", host, "http://localhost:8080"))),
            200);
  for (const char* origin : {"http://evil.example", "http://127.0.0.1:9999",
                             "https://127.0.0.1:8080", "null",
                             "http://127.0.0.1:8080.evil.example"}) {
    for (const char* method : {"POST", "PUT", "DELETE", "PATCH"}) {
      const absl::Status refused = guard.Check(Site(method, host, origin));
      EXPECT_EQ(Code(refused), 403) << method << " " << origin;
      EXPECT_NE(refused.message().find("header Origin"), std::string::npos);
      EXPECT_NE(refused.message().find(origin), std::string::npos);
    }
  }
  // Reads are not refused for their origin (the Host check guards them).
  EXPECT_EQ(Code(guard.Check(Site("GET", host, "http://evil.example"))), 200);
  // Without Origin, the Referer's origin counts.
  EXPECT_EQ(Code(guard.Check(Site("DELETE", host, "", "", false,
                                  "http://evil.example/page.html"))),
            403);
  EXPECT_EQ(Code(guard.Check(Site("DELETE", host, "", "", false,
                                  "http://127.0.0.1:8080/index.html"))),
            200);
}

TEST(CrossSiteGuardTest, BlindBodiesNeedTheClientHeader) {
  const CrossSiteGuard guard("127.0.0.1", 8080, false, {});
  const std::string host = "127.0.0.1:8080";
  for (const char* type : {"", "text/plain", "text/plain;charset=UTF-8",
                           "application/x-www-form-urlencoded",
                           "Multipart/Form-Data; boundary=x"}) {
    const absl::Status refused = guard.Check(Site("POST", host, "", type));
    EXPECT_EQ(Code(refused), 403) << type;
    EXPECT_NE(refused.message().find("X-Objmem-Client"), std::string::npos);
    EXPECT_EQ(Code(guard.Check(Site("POST", host, "", type, true))), 200)
        << type;
  }
  for (const char* type : {"application/octet-stream", "application/json"}) {
    EXPECT_EQ(Code(guard.Check(Site("POST", host, "", type))), 200) << type;
  }
  // DELETE is never a simple request: a foreign page needs a preflight.
  EXPECT_EQ(Code(guard.Check(Site("DELETE", host, "", ""))), 200);
}

TEST(CrossSiteGuardTest, CorsOnlyForTheGrantedOrigin) {
  const CrossSiteGuard closed("127.0.0.1", 8080, false, {});
  EXPECT_TRUE(closed.CorsHeaders("http://dashboard.example", true).empty());
  const CrossSiteGuard open("127.0.0.1", 8080, false,
                            Cors("https://dashboard.example:8443"));
  EXPECT_EQ(Code(open.Check(Site("POST", "127.0.0.1:8080",
                                 "https://dashboard.example:8443"))),
            200);
  EXPECT_EQ(
      Code(open.Check(Site("POST", "127.0.0.1:8080", "https://evil.example"))),
      403);
  EXPECT_TRUE(open.CorsHeaders("https://evil.example", true).empty());
  const auto headers = open.CorsHeaders("https://dashboard.example:8443", true);
  ASSERT_FALSE(headers.empty());
  EXPECT_EQ(headers[0].first, "Access-Control-Allow-Origin");
  EXPECT_EQ(headers[0].second, "https://dashboard.example:8443");
}

TEST(CrossSiteGuardTest, BadOptionsNameTheFlag) {
  EXPECT_TRUE(CrossSiteGuard::ValidateOptions({}).ok());
  EXPECT_NE(CrossSiteGuard::ValidateOptions(Hosts({"a b"}))
                .message()
                .find("http_allowed_hosts"),
            std::string::npos);
  for (const char* origin :
       {"dashboard.example", "ftp://x", "https://x/path", "https://"}) {
    const absl::Status bad = CrossSiteGuard::ValidateOptions(Cors(origin));
    EXPECT_EQ(bad.code(), absl::StatusCode::kInvalidArgument) << origin;
    EXPECT_NE(bad.message().find("http_cors_origin"), std::string::npos);
  }
}

}  // namespace
}  // namespace objmem::http
