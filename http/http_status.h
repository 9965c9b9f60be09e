#ifndef OBJMEM_HTTP_HTTP_STATUS_H_
#define OBJMEM_HTTP_HTTP_STATUS_H_

#include <string>

#include "absl/status/status.h"

namespace objmem::http {

// The one place where errors become HTTP statuses: the canonical code (the
// one the gRPC service answered, or the front door's own) → the HTTP status,
// as Google's API gateways map them: INVALID_ARGUMENT 400, UNAUTHENTICATED
// 401, PERMISSION_DENIED 403, NOT_FOUND 404, ALREADY_EXISTS 409,
// RESOURCE_EXHAUSTED 429, UNAVAILABLE 503, DEADLINE_EXCEEDED 504, ...
int HttpStatusOf(absl::StatusCode code);

// The JSON body of every error: {"error": {"code": "NOT_FOUND", "http": 404,
// "message": "..."}}.
std::string ErrorBody(const absl::Status& status, int http_status);

}  // namespace objmem::http

#endif  // OBJMEM_HTTP_HTTP_STATUS_H_
