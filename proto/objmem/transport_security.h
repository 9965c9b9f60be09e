#ifndef OBJMEM_PROTO_OBJMEM_TRANSPORT_SECURITY_H_
#define OBJMEM_PROTO_OBJMEM_TRANSPORT_SECURITY_H_

#include <initializer_list>
#include <optional>
#include <string>
#include <string_view>

#include "absl/status/statusor.h"

namespace objmem {

// The PEM files a server's ports are served with, gRPC's and HTTP's alike.
struct TlsFiles {
  // Certificate chain and private key: both or neither. Without them the
  // ports speak plaintext, which only loopback addresses may.
  std::string cert;
  std::string key;
  // CA certificates; when set, every client must present a certificate one
  // of them signed. Needs cert and key.
  std::string client_ca;
};

// The files' contents (client_ca empty when not set).
struct TlsPem {
  std::string cert;
  std::string key;
  std::string client_ca;
};

// The one check of a server's transport, for every port it listens on
// (`listens`; empty entries are ports that are off): tls.cert and tls.key go
// together, tls.client_ca needs them, and without them every address must
// be loopback (IsLoopbackAddress). Reads the files. Returns their contents,
// or nullopt for plaintext. InvalidArgument naming the field for a broken
// pair or an unreadable file; FailedPrecondition naming the address for
// plaintext beyond loopback.
absl::StatusOr<std::optional<TlsPem>> LoadTransportSecurity(
    const TlsFiles& tls, std::initializer_list<std::string_view> listens);

}  // namespace objmem

#endif  // OBJMEM_PROTO_OBJMEM_TRANSPORT_SECURITY_H_
