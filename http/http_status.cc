#include "http/http_status.h"

#include <nlohmann/json.hpp>
#include <optional>

#include "absl/strings/cord.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"

namespace objmem::http {
namespace {

constexpr const char* kHttpStatusPayload = "objmem.http/status";
constexpr const char* kAllowPayload = "objmem.http/allow";

}  // namespace

absl::Status WithHttpStatus(absl::Status status, int http_status) {
  status.SetPayload(kHttpStatusPayload, absl::Cord(absl::StrCat(http_status)));
  return status;
}

absl::Status MethodNotAllowed(std::string_view method, std::string_view path,
                              std::string_view allowed) {
  absl::Status status =
      WithHttpStatus(absl::UnimplementedError(absl::StrCat(
                         std::string(method), " ", std::string(path),
                         ": method not allowed; use ", std::string(allowed))),
                     405);
  status.SetPayload(kAllowPayload, absl::Cord(std::string(allowed)));
  return status;
}

std::string AllowedMethods(const absl::Status& status) {
  const auto allowed = status.GetPayload(kAllowPayload);
  return allowed ? std::string(*allowed) : std::string();
}

int HttpStatusOf(const absl::Status& status) {
  if (const auto attached = status.GetPayload(kHttpStatusPayload)) {
    int http_status = 0;
    if (absl::SimpleAtoi(std::string(*attached), &http_status)) {
      return http_status;
    }
  }
  switch (status.code()) {
    case absl::StatusCode::kOk:
      return 200;
    case absl::StatusCode::kInvalidArgument:
    case absl::StatusCode::kFailedPrecondition:
    case absl::StatusCode::kOutOfRange:
      return 400;
    case absl::StatusCode::kUnauthenticated:
      return 401;
    case absl::StatusCode::kPermissionDenied:
      return 403;
    case absl::StatusCode::kNotFound:
      return 404;
    case absl::StatusCode::kAlreadyExists:
    case absl::StatusCode::kAborted:
      return 409;
    case absl::StatusCode::kResourceExhausted:
      return 429;
    case absl::StatusCode::kCancelled:
      return 499;
    case absl::StatusCode::kUnimplemented:
      return 501;
    case absl::StatusCode::kUnavailable:
      return 503;
    case absl::StatusCode::kDeadlineExceeded:
      return 504;
    default:  // UNKNOWN, INTERNAL, DATA_LOSS
      return 500;
  }
}

std::string ErrorBody(const absl::Status& status) {
  nlohmann::json body;
  body["error"] = {{"code", absl::StatusCodeToString(status.code())},
                   {"http", HttpStatusOf(status)},
                   {"message", std::string(status.message())}};
  // Messages quote what the caller sent, which need not be UTF-8.
  return body.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

}  // namespace objmem::http
