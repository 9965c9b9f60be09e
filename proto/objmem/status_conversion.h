#ifndef OBJMEM_PROTO_OBJMEM_STATUS_CONVERSION_H_
#define OBJMEM_PROTO_OBJMEM_STATUS_CONVERSION_H_

#include <grpcpp/support/status.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <optional>
#include <string>

#include "absl/status/status.h"
#include "absl/strings/cord.h"
#include "absl/strings/numbers.h"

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

// A refusal's push-back: how long the caller should wait before it tries
// again (a call over its robot's share). Inside a process it rides on the
// status as a payload; on the wire it is gRPC's trailing metadata
// grpc-retry-pushback-ms, which gRPC's retry policy obeys; over HTTP the
// Retry-After header.
inline constexpr char kRetryPushbackKey[] = "grpc-retry-pushback-ms";

inline absl::Status WithRetryPushback(absl::Status status,
                                      std::chrono::milliseconds wait) {
  status.SetPayload(
      kRetryPushbackKey,
      absl::Cord(std::to_string(std::max<int64_t>(0, wait.count()))));
  return status;
}

inline std::optional<std::chrono::milliseconds> RetryPushback(
    const absl::Status& status) {
  const auto payload = status.GetPayload(kRetryPushbackKey);
  int64_t wait = 0;
  if (!payload || !absl::SimpleAtoi(std::string(*payload), &wait) || wait < 0) {
    return std::nullopt;
  }
  return std::chrono::milliseconds(wait);
}

// FromGrpcStatus, with the push-back the server's trailing metadata gave.
template <typename Metadata>
absl::Status FromGrpcStatus(const grpc::Status& status,
                            const Metadata& trailing) {
  absl::Status converted = FromGrpcStatus(status);
  auto it = trailing.find(kRetryPushbackKey);
  int64_t wait = 0;
  if (it != trailing.end() &&
      absl::SimpleAtoi(std::string(it->second.data(), it->second.size()),
                       &wait)) {
    converted = WithRetryPushback(converted, std::chrono::milliseconds(wait));
  }
  return converted;
}

}  // namespace objmem

#endif  // OBJMEM_PROTO_OBJMEM_STATUS_CONVERSION_H_
