#ifndef OBJMEM_HTTP_HTTP_STATUS_H_
#define OBJMEM_HTTP_HTTP_STATUS_H_

#include <string>
#include <string_view>

#include "absl/status/status.h"

namespace objmem::http {

// Refusals only HTTP has (a wrong method, a body over the limit, what
// cpp-httplib refuses itself), as a canonical status that carries its HTTP
// status along, as grpc-gateway's HTTPStatusError does: `status` with
// `http_status` attached.
absl::Status WithHttpStatus(absl::Status status, int http_status);
// 405 with the methods allowed (the Allow header), as UNIMPLEMENTED.
absl::Status MethodNotAllowed(std::string_view method, std::string_view path,
                              std::string_view allowed);
// The methods a MethodNotAllowed status allows; empty for any other.
std::string AllowedMethods(const absl::Status& status);

// The one place where errors become HTTP statuses: the status attached by
// WithHttpStatus, else its canonical code (the one the gRPC service
// answered, or the front door's own) as Google's API gateways map them:
// INVALID_ARGUMENT 400, UNAUTHENTICATED 401, PERMISSION_DENIED 403,
// NOT_FOUND 404, ALREADY_EXISTS 409, RESOURCE_EXHAUSTED 429,
// UNIMPLEMENTED 501, UNAVAILABLE 503, DEADLINE_EXCEEDED 504, ...
int HttpStatusOf(const absl::Status& status);

// The JSON body of every error: {"error": {"code": "NOT_FOUND", "http": 404,
// "message": "..."}}.
std::string ErrorBody(const absl::Status& status);

}  // namespace objmem::http

#endif  // OBJMEM_HTTP_HTTP_STATUS_H_
