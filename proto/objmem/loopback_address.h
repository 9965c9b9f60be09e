#ifndef OBJMEM_PROTO_OBJMEM_LOOPBACK_ADDRESS_H_
#define OBJMEM_PROTO_OBJMEM_LOOPBACK_ADDRESS_H_

#include <string_view>

namespace objmem {

// Where objmem-server listens, and its clients connect, unless told.
inline constexpr std::string_view kDefaultServerAddress = "127.0.0.1:50051";

// Whether a host (a name or address, IPv6 with or without brackets) is
// this machine only: 127.0.0.0/8, ::1 or localhost. The one rule for both
// ports: gRPC's plaintext and token defaults, and the HTTP port's Host and
// Origin checks.
inline bool IsLoopbackHost(std::string_view host) {
  if (host.size() >= 2 && host.front() == '[' && host.back() == ']') {
    host = host.substr(1, host.size() - 2);
  }
  return host == "localhost" || host == "::1" || host.substr(0, 4) == "127.";
}

// Whether a listening host is every interface: empty, 0.0.0.0 or ::.
inline bool IsWildcardHost(std::string_view host) {
  return host.empty() || host == "0.0.0.0" || host == "::" || host == "[::]";
}

// Whether a gRPC target names this machine only: "host:port" (or
// "[v6]:port") with host 127.0.0.0/8, [::1] or localhost, or a list of such
// addresses, "ipv4:127.0.0.1:50051,127.0.0.1:50052" (or ipv6:). The server
// allows plaintext and no tokens there, and the load generator loads
// nothing else.
inline bool IsLoopbackAddress(std::string_view target) {
  for (std::string_view scheme : {"ipv4:", "ipv6:"}) {
    if (target.substr(0, scheme.size()) == scheme) {
      target.remove_prefix(scheme.size());
    }
  }
  while (true) {
    const size_t comma = target.find(',');
    std::string_view address = target.substr(0, comma);
    if (!IsLoopbackHost(address.substr(0, address.rfind(':')))) return false;
    if (comma == std::string_view::npos) return true;
    target.remove_prefix(comma + 1);
  }
}

}  // namespace objmem

#endif  // OBJMEM_PROTO_OBJMEM_LOOPBACK_ADDRESS_H_
