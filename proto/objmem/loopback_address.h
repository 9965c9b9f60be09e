#ifndef OBJMEM_PROTO_OBJMEM_LOOPBACK_ADDRESS_H_
#define OBJMEM_PROTO_OBJMEM_LOOPBACK_ADDRESS_H_

#include <string_view>

namespace objmem {

// Whether a gRPC "host:port" (or "[v6]:port") names this machine only:
// 127.0.0.0/8, [::1] or localhost. The server allows plaintext and no
// tokens there, and the load generator loads nothing else.
inline bool IsLoopbackAddress(std::string_view address) {
  std::string_view host = address.substr(0, address.rfind(':'));
  if (host.size() >= 2 && host.front() == '[' && host.back() == ']') {
    host = host.substr(1, host.size() - 2);
  }
  return host == "localhost" || host == "::1" || host.substr(0, 4) == "127.";
}

}  // namespace objmem

#endif  // OBJMEM_PROTO_OBJMEM_LOOPBACK_ADDRESS_H_
