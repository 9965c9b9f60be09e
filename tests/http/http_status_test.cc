// The one mapping from statuses to HTTP: canonical codes as Google's
// gateways map them, refusals only HTTP has carried on the status, and the
// error answer every route gives (body, WWW-Authenticate, Allow).
#include "http/http_status.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "http/json_api.h"

namespace objmem::http {
namespace {

TEST(HttpStatusTest, CanonicalCodesMapAsTheGatewaysDo) {
  const std::pair<absl::Status, int> cases[] = {
      {absl::OkStatus(), 200},
      {absl::InvalidArgumentError("x"), 400},
      {absl::FailedPreconditionError("x"), 400},
      {absl::OutOfRangeError("x"), 400},
      {absl::UnauthenticatedError("x"), 401},
      {absl::PermissionDeniedError("x"), 403},
      {absl::NotFoundError("x"), 404},
      {absl::AlreadyExistsError("x"), 409},
      {absl::AbortedError("x"), 409},
      {absl::ResourceExhaustedError("x"), 429},
      {absl::CancelledError("x"), 499},
      {absl::InternalError("x"), 500},
      {absl::DataLossError("x"), 500},
      {absl::UnknownError("x"), 500},
      // What the service answers UNIMPLEMENTED is 501, not a wrong method.
      {absl::UnimplementedError("x"), 501},
      {absl::UnavailableError("x"), 503},
      {absl::DeadlineExceededError("x"), 504},
  };
  for (const auto& [status, http] : cases) {
    EXPECT_EQ(HttpStatusOf(status), http) << status;
    EXPECT_EQ(ErrorResponse(status).status, http) << status;
  }
}

TEST(HttpStatusTest, HttpOnlyRefusalsCarryTheirStatus) {
  const absl::Status wrong = MethodNotAllowed("PUT", "/v1/info", "GET");
  EXPECT_EQ(wrong.code(), absl::StatusCode::kUnimplemented);
  EXPECT_EQ(HttpStatusOf(wrong), 405);
  EXPECT_EQ(AllowedMethods(wrong), "GET");
  EXPECT_EQ(wrong.message(), "PUT /v1/info: method not allowed; use GET");
  EXPECT_EQ(AllowedMethods(absl::UnimplementedError("x")), "");

  const absl::Status large =
      WithHttpStatus(absl::ResourceExhaustedError("too big"), 413);
  EXPECT_EQ(HttpStatusOf(large), 413);
  EXPECT_EQ(large.code(), absl::StatusCode::kResourceExhausted);
}

TEST(HttpStatusTest, ErrorAnswersCarryBodyAndHeaders) {
  const ApiResponse wrong =
      ErrorResponse(MethodNotAllowed("POST", "/v1/categories", "GET, DELETE"));
  EXPECT_EQ(wrong.status, 405);
  ASSERT_EQ(wrong.headers.size(), 1u);
  EXPECT_EQ(wrong.headers[0].first, "Allow");
  EXPECT_EQ(wrong.headers[0].second, "GET, DELETE");
  const nlohmann::json body = nlohmann::json::parse(wrong.body);
  EXPECT_EQ(body["error"]["code"], "UNIMPLEMENTED");
  EXPECT_EQ(body["error"]["http"], 405);
  EXPECT_EQ(body["error"]["message"],
            "POST /v1/categories: method not allowed; use GET, DELETE");

  const ApiResponse who = ErrorResponse(absl::UnauthenticatedError("token?"));
  EXPECT_EQ(who.status, 401);
  ASSERT_EQ(who.headers.size(), 1u);
  EXPECT_EQ(who.headers[0].first, "WWW-Authenticate");
  // A message that is not UTF-8 still makes a JSON body.
  const ApiResponse bytes =
      ErrorResponse(absl::InvalidArgumentError("label '\xff\xfe' is bad"));
  EXPECT_TRUE(nlohmann::json::accept(bytes.body)) << bytes.body;
}

}  // namespace
}  // namespace objmem::http
