#include "objmem/transport_security.h"

#include <fstream>
#include <sstream>

#include "absl/strings/str_cat.h"
#include "objmem/loopback_address.h"

namespace objmem {
namespace {

absl::StatusOr<std::string> ReadPem(const std::string& path,
                                    std::string_view field) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  if (!in || text.str().empty()) {
    return absl::InvalidArgumentError(absl::StrCat(
        std::string(field), " ", path, " cannot be read (a PEM file)"));
  }
  return text.str();
}

}  // namespace

absl::StatusOr<std::optional<TlsPem>> LoadTransportSecurity(
    const TlsFiles& tls, std::initializer_list<std::string_view> listens) {
  if (tls.cert.empty() != tls.key.empty()) {
    return absl::InvalidArgumentError(
        "tls.cert and tls.key go together: give both or neither");
  }
  if (tls.cert.empty()) {
    if (!tls.client_ca.empty()) {
      return absl::InvalidArgumentError(
          "tls.client_ca needs tls.cert and tls.key");
    }
    for (std::string_view listen : listens) {
      if (!listen.empty() && !IsLoopbackAddress(listen)) {
        return absl::FailedPreconditionError(absl::StrCat(
            "listening on ", std::string(listen),
            " in plaintext: that is allowed on loopback only; give tls.cert "
            "and tls.key"));
      }
    }
    return std::nullopt;
  }
  TlsPem pem;
  absl::StatusOr<std::string> cert = ReadPem(tls.cert, "tls.cert");
  if (!cert.ok()) return cert.status();
  pem.cert = *std::move(cert);
  absl::StatusOr<std::string> key = ReadPem(tls.key, "tls.key");
  if (!key.ok()) return key.status();
  pem.key = *std::move(key);
  if (!tls.client_ca.empty()) {
    absl::StatusOr<std::string> ca = ReadPem(tls.client_ca, "tls.client_ca");
    if (!ca.ok()) return ca.status();
    pem.client_ca = *std::move(ca);
  }
  return pem;
}

}  // namespace objmem
