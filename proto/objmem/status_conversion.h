#ifndef OBJMEM_PROTO_OBJMEM_STATUS_CONVERSION_H_
#define OBJMEM_PROTO_OBJMEM_STATUS_CONVERSION_H_

#include <grpcpp/support/status.h>

#include <string>

#include "absl/status/status.h"

namespace objmem {

// The one place where errors cross gRPC: the core's and storage's errors
// become the service's statuses, and what a server answered becomes an
// error again (in the clients, the HTTP front door, a replica forwarding a
// call). Abseil's canonical codes are gRPC's, so code and message carry
// over.
inline grpc::Status ToGrpcStatus(const absl::Status& status) {
  if (status.ok()) return grpc::Status::OK;
  return grpc::Status(static_cast<grpc::StatusCode>(status.code()),
                      std::string(status.message()));
}

inline absl::Status FromGrpcStatus(const grpc::Status& status) {
  return absl::Status(static_cast<absl::StatusCode>(status.error_code()),
                      status.error_message());
}

}  // namespace objmem

#endif  // OBJMEM_PROTO_OBJMEM_STATUS_CONVERSION_H_
