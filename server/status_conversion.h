#ifndef OBJMEM_SERVER_STATUS_CONVERSION_H_
#define OBJMEM_SERVER_STATUS_CONVERSION_H_

#include <grpcpp/support/status.h>

#include "absl/status/status.h"

namespace objmem::server {

// The one place where the core's and storage's errors become gRPC statuses
// (and a peer replica's gRPC status becomes an error).
// Abseil's canonical codes are gRPC's, so the code and message carry over.
grpc::Status ToGrpcStatus(const absl::Status& status);
// And back, for what another replica answered a forwarded call.
absl::Status FromGrpcStatus(const grpc::Status& status);

}  // namespace objmem::server

#endif  // OBJMEM_SERVER_STATUS_CONVERSION_H_
