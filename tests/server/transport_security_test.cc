// LoadTransportSecurity, the one check of both ports' transport: each broken
// rule is refused naming the field or the address, and good files are read.
#include "objmem/transport_security.h"

#include <gtest/gtest.h>

#include <fstream>

#include "objmem/loopback_address.h"
#include "tests/test_data.h"

namespace objmem {
namespace {

TEST(TransportSecurityTest, PlaintextOnlyOnLoopback) {
  absl::StatusOr<std::optional<TlsPem>> loopback =
      LoadTransportSecurity({}, {"127.0.0.1:0", "", "[::1]:80"});
  ASSERT_TRUE(loopback.ok()) << loopback.status();
  EXPECT_FALSE(loopback->has_value());
  // The HTTP port counts as much as the gRPC one.
  absl::StatusOr<std::optional<TlsPem>> beyond =
      LoadTransportSecurity({}, {"127.0.0.1:0", "0.0.0.0:8080"});
  EXPECT_EQ(beyond.status().code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_NE(beyond.status().message().find("0.0.0.0:8080"), std::string::npos)
      << beyond.status();
}

// The one rule of what is this machine, which the HTTP port's Host check
// (CrossSiteGuard) and the gRPC port's plaintext rule both use.
TEST(TransportSecurityTest, LoopbackIsAllOf127AndIpv6OneAndLocalhost) {
  for (const char* host :
       {"127.0.0.1", "127.0.0.2", "127.255.0.1", "localhost", "::1", "[::1]"}) {
    EXPECT_TRUE(IsLoopbackHost(host)) << host;
  }
  for (const char* host : {"128.0.0.1", "10.0.0.1", "0.0.0.0", "::", "[::]",
                           "localhost.evil.example", "", "1.127.0.0"}) {
    EXPECT_FALSE(IsLoopbackHost(host)) << host;
  }
  EXPECT_TRUE(IsLoopbackAddress("127.0.0.2:50051"));
  EXPECT_TRUE(IsLoopbackAddress("ipv4:127.0.0.1:1,127.0.0.2:2"));
  EXPECT_FALSE(IsLoopbackAddress("ipv4:127.0.0.1:1,10.0.0.1:2"));
  EXPECT_TRUE(IsLoopbackAddress(kDefaultServerAddress));
  for (const char* host : {"", "0.0.0.0", "::", "[::]"}) {
    EXPECT_TRUE(IsWildcardHost(host)) << host;
  }
  EXPECT_FALSE(IsWildcardHost("127.0.0.1"));
}

TEST(TransportSecurityTest, BrokenPairsAndUnreadableFilesNameTheField) {
  testing::TempDir dir;
  const std::string pem = dir.path() + "/x.pem";
  std::ofstream(pem) << "-----BEGIN CERTIFICATE-----\n";
  const std::pair<TlsFiles, std::string> cases[] = {
      {{pem, "", ""}, "tls.cert and tls.key go together"},
      {{"", pem, ""}, "tls.cert and tls.key go together"},
      {{"", "", pem}, "tls.client_ca needs tls.cert and tls.key"},
      {{dir.path() + "/none.pem", pem, ""}, "tls.cert "},
      {{pem, dir.path() + "/none.pem", ""}, "tls.key "},
      {{pem, pem, dir.path() + "/none.pem"}, "tls.client_ca "},
  };
  for (const auto& [files, fragment] : cases) {
    absl::StatusOr<std::optional<TlsPem>> loaded =
        LoadTransportSecurity(files, {"127.0.0.1:0"});
    EXPECT_EQ(loaded.status().code(), absl::StatusCode::kInvalidArgument)
        << fragment;
    EXPECT_NE(loaded.status().message().find(fragment), std::string::npos)
        << loaded.status();
  }
  absl::StatusOr<std::optional<TlsPem>> read =
      LoadTransportSecurity({pem, pem, pem}, {"0.0.0.0:1"});
  ASSERT_TRUE(read.ok()) << read.status();
  ASSERT_TRUE(read->has_value());
  EXPECT_EQ((*read)->cert, "-----BEGIN CERTIFICATE-----\n");
  EXPECT_EQ((*read)->client_ca, (*read)->key);
}

}  // namespace
}  // namespace objmem
