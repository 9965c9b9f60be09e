#ifndef OBJMEM_HTTP_JSON_API_H_
#define OBJMEM_HTTP_JSON_API_H_

#include <grpcpp/channel.h>

#include <chrono>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "absl/status/statusor.h"
#include "objmem/v1/perceptual_memory.grpc.pb.h"

namespace objmem::http {

// An HTTP request as the API sees it, once cpp-httplib has parsed it.
struct ApiRequest {
  std::string method;                             // GET, POST, DELETE, ...
  std::string path;                               // decoded, without the query
  std::multimap<std::string, std::string> query;  // decoded
  std::string authorization;                      // the header, or empty
  std::string robot_id;                           // X-Robot-Id, or empty
  std::string content_type;
  std::string accept;  // the Accept header, or empty
  std::string body;
};

struct ApiResponse {
  int status = 200;
  std::string content_type = "application/json";
  std::string body;
  std::vector<std::pair<std::string, std::string>> headers;
};

// An error as every HTTP answer carries it: HttpStatusOf, ErrorBody, on 401
// the WWW-Authenticate challenge, on 405 the Allow header, with a
// push-back (a call over its robot's share, 429) Retry-After.
ApiResponse ErrorResponse(const absl::Status& status);

// The JSON API under /v1/: each route one call of the gRPC service, made
// over `channel` (in-process) with the request's credentials, so HTTP gets
// gRPC's admission, authentication, roles, validation, metrics and logs
// unchanged. Routes (README "HTTP and the console"):
//   GET    /v1/info
//   GET    /v1/categories                 DELETE /v1/categories/NAME
//   GET    /v1/instances?category=&robot=&page_size=&page_token=
//   GET    /v1/instances/ID               DELETE /v1/instances/ID
//   POST   /v1/recognize?top_k=           body: a cloud
//   POST   /v1/recognize-scene?top_k=&include_points=&OPTION=
//                                          body: a whole frame (SceneFromBody)
//   POST   /v1/teach?label=               body: a cloud
//   POST   /v1/correct?label=&recognition_id=   body: a cloud, or none
//   POST   /v1/decode                     body: a .pcd/.ply file → JSON cloud
//          (the console draws a dropped file with it; no service call, so
//          `authorize` checks its token)
// Reads also take min_memory_version=. A bad query parameter or body is 400
// naming it and its limit; an unknown route 404; a wrong method 405 (with
// Allow). Thread-safe.
class JsonApi {
 public:
  // A request's Authorization header → OK, or why it may not read the
  // memory (Unauthenticated, PermissionDenied). Null: no tokens.
  using Authorize = std::function<absl::Status(const std::string&)>;

  // Calls without X-Robot-Id speak for robot "console" (without tokens;
  // with them the token names the robot).
  JsonApi(std::shared_ptr<grpc::Channel> channel,
          std::chrono::milliseconds deadline, Authorize authorize);

  ApiResponse Handle(const ApiRequest& request) const;

 private:
  absl::StatusOr<ApiResponse> Route(const ApiRequest& request) const;
  // Makes one unary call with the request's credentials and deadline.
  template <typename Request, typename Response>
  absl::StatusOr<Response> Call(
      grpc::Status (v1::PerceptualMemory::Stub::*method)(grpc::ClientContext*,
                                                         const Request&,
                                                         Response*),
      const Request& message, const ApiRequest& request) const;
  absl::StatusOr<ApiResponse> Recognize(const ApiRequest& request) const;
  absl::StatusOr<ApiResponse> RecognizeScene(const ApiRequest& request) const;
  // POST /v1/track?session=S[&stamp=T][&position=X,Y,Z&orientation=X,Y,Z,W]
  // [&frame_id=F][&fixed_frame=M] and the scene's parameters: one frame of
  // a tracking session (TrackFrame). The session's tracking options are the
  // server's.
  absl::StatusOr<ApiResponse> Track(const ApiRequest& request) const;
  absl::StatusOr<ApiResponse> Sightings(const ApiRequest& request) const;
  // GET /v1/sessions?robot=: the tracking sessions open on the replica.
  absl::StatusOr<ApiResponse> Sessions(const ApiRequest& request) const;
  // GET /v1/sessions/frame?robot=&session=&after_frame=&points=: a
  // session's latest frame (GetSession), with its points as a frame body
  // when points=true and the request accepts one.
  absl::StatusOr<ApiResponse> SessionFrame(const ApiRequest& request) const;
  absl::StatusOr<ApiResponse> Teach(const ApiRequest& request) const;
  absl::StatusOr<ApiResponse> Correct(const ApiRequest& request) const;
  absl::StatusOr<ApiResponse> Decode(const ApiRequest& request) const;
  absl::StatusOr<ApiResponse> Categories(const ApiRequest& request) const;
  absl::StatusOr<ApiResponse> Forget(const ApiRequest& request,
                                     std::string_view name) const;
  absl::StatusOr<ApiResponse> Instances(const ApiRequest& request) const;
  absl::StatusOr<ApiResponse> Instance(const ApiRequest& request,
                                       std::string_view id) const;
  absl::StatusOr<ApiResponse> Delete(const ApiRequest& request,
                                     std::string_view id) const;
  absl::StatusOr<ApiResponse> Info(const ApiRequest& request) const;
  // GET /v1/tokens, POST /v1/tokens?robot=R&role=ROLE[&expires_in_seconds=S]
  // [&max_calls_in_flight=N][&max_calls_per_second=R] (the secret in the
  // answer, this once), DELETE /v1/tokens/ROBOT: an admin's.
  absl::StatusOr<ApiResponse> Tokens(const ApiRequest& request) const;
  absl::StatusOr<ApiResponse> AddToken(const ApiRequest& request) const;
  absl::StatusOr<ApiResponse> RevokeToken(const ApiRequest& request,
                                          std::string_view robot) const;
  // GET /v1/audit[?robot=R][&since=T][&before=ID][&limit=N]: who changed
  // the memory, newest first (T as ParseTimeOrAge takes it).
  absl::StatusOr<ApiResponse> Audit(const ApiRequest& request) const;
  absl::StatusOr<ApiResponse> Review(const ApiRequest& request) const;
  absl::StatusOr<ApiResponse> ReviewEntry(const ApiRequest& request,
                                          std::string_view id) const;
  absl::StatusOr<ApiResponse> AnswerReview(const ApiRequest& request,
                                           std::string_view id) const;

  std::unique_ptr<v1::PerceptualMemory::Stub> stub_;
  const std::chrono::milliseconds deadline_;
  const Authorize authorize_;
};

}  // namespace objmem::http

#endif  // OBJMEM_HTTP_JSON_API_H_
