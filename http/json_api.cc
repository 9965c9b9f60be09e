#include "http/json_api.h"

#include <grpcpp/client_context.h>

#include <algorithm>
#include <chrono>
#include <limits>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>

#include "absl/strings/ascii.h"
#include "absl/strings/match.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_split.h"
#include "http/http_status.h"
#include "http/json_mapping.h"
#include "objmem/status_conversion.h"

namespace objmem::http {
namespace {

using nlohmann::json;

ApiResponse Json(const json& body) {
  ApiResponse response;
  response.body = body.dump(-1, ' ', false, json::error_handler_t::replace);
  return response;
}

bool AcceptsFrame(const ApiRequest& request) {
  return request.accept.find(kFrameContentType) != std::string::npos;
}

// The answer with the frame it is about (FrameBody) when the request
// accepts that, else the answer alone.
ApiResponse JsonOrFrame(const ApiRequest& request, const json& answer,
                        const v1::PointCloud& cloud, uint32_t width,
                        uint32_t height) {
  if (!AcceptsFrame(request)) return Json(answer);
  ApiResponse response;
  response.content_type = std::string(kFrameContentType);
  response.body = FrameBody(cloud, width, height, answer);
  return response;
}

// A route's query parameters: only those it takes, each at most once.
class Query {
 public:
  static absl::StatusOr<Query> Check(
      const ApiRequest& request, const std::vector<std::string_view>& takes) {
    Query query;
    for (const auto& [name, value] : request.query) {
      if (std::find(takes.begin(), takes.end(), name) == takes.end()) {
        return absl::InvalidArgumentError(absl::StrCat(
            "query parameter '", name, "' is unknown; ", request.method, " ",
            request.path, " takes ",
            takes.size() == 0 ? std::string("none")
                              : absl::StrJoin(std::vector<std::string>(
                                                  takes.begin(), takes.end()),
                                              ", ")));
      }
      if (!query.values_.emplace(name, value).second) {
        return absl::InvalidArgumentError(absl::StrCat(
            "query parameter '", name, "' is given twice; give it once"));
      }
    }
    return query;
  }

  std::optional<std::string> Text(const std::string& name) const {
    auto it = values_.find(name);
    if (it == values_.end()) return std::nullopt;
    return it->second;
  }

  // An integer parameter within [min, max], or nullopt when absent. The
  // range is the message field's type: the service owns the limits.
  absl::StatusOr<std::optional<int64_t>> Integer(
      const std::string& name,
      int64_t min = std::numeric_limits<int32_t>::min(),
      int64_t max = std::numeric_limits<int32_t>::max()) const {
    std::optional<std::string> text = Text(name);
    if (!text) return std::nullopt;
    int64_t value = 0;
    if (!absl::SimpleAtoi(*text, &value) || value < min || value > max) {
      return absl::InvalidArgumentError(
          absl::StrCat(name, " is '", text->substr(0, 40),
                       "'; it must be an integer in [", min, ", ", max, "]"));
    }
    return value;
  }

  // min_memory_version, set on a read request when given.
  template <typename Request>
  absl::Status MinVersion(Request& request) const {
    absl::StatusOr<std::optional<int64_t>> version =
        Integer("min_memory_version", 0, std::numeric_limits<int64_t>::max());
    if (!version.ok()) return version.status();
    if (*version) request.set_min_memory_version(**version);
    return absl::OkStatus();
  }

  absl::StatusOr<std::string> Label(std::string_view route) const {
    std::optional<std::string> label = Text("label");
    if (!label) {
      return absl::InvalidArgumentError(absl::StrCat(
          "label is missing; POST ", std::string(route), "?label=CATEGORY"));
    }
    return *label;
  }

 private:
  std::map<std::string, std::string> values_;
};

// `count` comma-separated numbers, or nullopt when absent.
absl::StatusOr<std::optional<std::vector<double>>> ParseNumbers(
    const Query& query, const std::string& name, size_t count,
    std::string_view what) {
  std::optional<std::string> text = query.Text(name);
  if (!text) return std::nullopt;
  std::vector<std::string> parts = absl::StrSplit(*text, ',');
  std::vector<double> values(parts.size());
  bool ok = parts.size() == count;
  for (size_t i = 0; ok && i < parts.size(); ++i) {
    ok = absl::SimpleAtod(parts[i], &values[i]);
  }
  if (!ok) {
    return absl::InvalidArgumentError(
        absl::StrCat(name, " is '", text->substr(0, 40), "'; it must be ",
                     std::string(what)));
  }
  return values;
}

// An instance's or review entry's id in the path (`what` names it).
absl::StatusOr<int64_t> ParsePathId(std::string_view what,
                                    std::string_view text) {
  int64_t id = 0;
  if (!absl::SimpleAtoi(std::string(text), &id) || id <= 0) {
    return absl::InvalidArgumentError(
        absl::StrCat(std::string(what), " '", std::string(text.substr(0, 40)),
                     "' in the path must be a positive integer"));
  }
  return id;
}

bool IsHeaderValue(std::string_view value) {
  return std::all_of(value.begin(), value.end(),
                     [](char c) { return c >= 0x20 && c < 0x7f; });
}

}  // namespace

ApiResponse ErrorResponse(const absl::Status& status) {
  ApiResponse response;
  response.status = HttpStatusOf(status);
  response.body = ErrorBody(status);
  if (response.status == 401) {
    response.headers.emplace_back("WWW-Authenticate",
                                  "Bearer realm=\"objmem\"");
  }
  if (std::string allowed = AllowedMethods(status); !allowed.empty()) {
    response.headers.emplace_back("Allow", std::move(allowed));
  }
  if (std::optional<std::chrono::milliseconds> wait = RetryPushback(status)) {
    // Whole seconds, rounded up: HTTP's Retry-After has no finer unit.
    response.headers.emplace_back("Retry-After",
                                  std::to_string((wait->count() + 999) / 1000));
  }
  return response;
}

JsonApi::JsonApi(std::shared_ptr<grpc::Channel> channel,
                 std::chrono::milliseconds deadline, Authorize authorize)
    : stub_(v1::PerceptualMemory::NewStub(std::move(channel))),
      deadline_(deadline),
      authorize_(std::move(authorize)) {}

template <typename Request, typename Response>
absl::StatusOr<Response> JsonApi::Call(
    grpc::Status (v1::PerceptualMemory::Stub::*method)(grpc::ClientContext*,
                                                       const Request&,
                                                       Response*),
    const Request& message, const ApiRequest& request) const {
  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() + deadline_);
  if (!request.authorization.empty()) {
    context.AddMetadata("authorization", request.authorization);
  }
  context.AddMetadata("x-robot-id",
                      request.robot_id.empty() ? "console" : request.robot_id);
  Response response;
  grpc::Status status = (stub_.get()->*method)(&context, message, &response);
  if (!status.ok()) {
    return FromGrpcStatus(status, context.GetServerTrailingMetadata());
  }
  return response;
}

ApiResponse JsonApi::Handle(const ApiRequest& request) const {
  // gRPC carries metadata as printable ASCII only.
  if (!IsHeaderValue(request.authorization) ||
      !IsHeaderValue(request.robot_id)) {
    const absl::Status bad = absl::InvalidArgumentError(
        "headers Authorization and X-Robot-Id must be printable ASCII");
    return ErrorResponse(bad);
  }
  absl::StatusOr<ApiResponse> response = Route(request);
  if (!response.ok()) return ErrorResponse(response.status());
  return *std::move(response);
}

absl::StatusOr<ApiResponse> JsonApi::Route(const ApiRequest& request) const {
  std::string_view path = request.path;
  const auto allow = [&](std::string_view methods) -> bool {
    return absl::StrContains(absl::StrCat(", ", std::string(methods), ","),
                             absl::StrCat(", ", request.method, ","));
  };
  const auto not_allowed = [&](std::string_view methods) {
    return MethodNotAllowed(request.method, request.path, methods);
  };
  if (path.substr(0, 4) == "/v1/") {
    path.remove_prefix(4);
    struct Fixed {
      std::string_view path, method;
      absl::StatusOr<ApiResponse> (JsonApi::*handler)(const ApiRequest&) const;
    };
    static constexpr Fixed kFixed[] = {
        {"info", "GET", &JsonApi::Info},
        {"categories", "GET", &JsonApi::Categories},
        {"instances", "GET", &JsonApi::Instances},
        {"sightings", "GET", &JsonApi::Sightings},
        {"sessions", "GET", &JsonApi::Sessions},
        {"sessions/frame", "GET", &JsonApi::SessionFrame},
        {"recognize", "POST", &JsonApi::Recognize},
        {"recognize-scene", "POST", &JsonApi::RecognizeScene},
        {"track", "POST", &JsonApi::Track},
        {"teach", "POST", &JsonApi::Teach},
        {"correct", "POST", &JsonApi::Correct},
        {"decode", "POST", &JsonApi::Decode},
        {"tokens", "GET", &JsonApi::Tokens},
        {"tokens", "POST", &JsonApi::AddToken},
        {"audit", "GET", &JsonApi::Audit},
        {"review", "GET", &JsonApi::Review},
    };
    std::string methods;
    for (const Fixed& route : kFixed) {
      if (path != route.path) continue;
      if (allow(route.method)) return (this->*route.handler)(request);
      if (!methods.empty()) methods += ", ";
      methods += route.method;
    }
    if (!methods.empty()) return not_allowed(methods);
    if (path.substr(0, 7) == "tokens/" && path.size() > 7) {
      if (!allow("DELETE")) return not_allowed("DELETE");
      return RevokeToken(request, path.substr(7));
    }
    if (path.substr(0, 7) == "review/" && path.size() > 7) {
      if (request.method == "GET") return ReviewEntry(request, path.substr(7));
      if (request.method == "POST")
        return AnswerReview(request, path.substr(7));
      return not_allowed("GET, POST");
    }
    if (path.substr(0, 11) == "categories/" && path.size() > 11) {
      if (!allow("DELETE")) return not_allowed("DELETE");
      return Forget(request, path.substr(11));
    }
    if (path.substr(0, 10) == "instances/" && path.size() > 10) {
      if (request.method == "GET") return Instance(request, path.substr(10));
      if (request.method == "DELETE") return Delete(request, path.substr(10));
      return not_allowed("GET, DELETE");
    }
  }
  return absl::NotFoundError(absl::StrCat(
      "no such resource: ", request.path,
      " (the API is under /v1/: info, categories, instances, sightings, "
      "recognize, recognize-scene, track, teach, correct, decode, "
      "tokens, audit, review)"));
}

absl::StatusOr<ApiResponse> JsonApi::Audit(const ApiRequest& request) const {
  absl::StatusOr<Query> query =
      Query::Check(request, {"robot", "since", "before", "limit"});
  if (!query.ok()) return query.status();
  v1::ListAuditRequest list;
  list.set_robot_id(query->Text("robot").value_or(""));
  if (std::optional<std::string> since = query->Text("since")) {
    absl::StatusOr<int64_t> micros =
        ParseTimeOrAge("since", *since,
                       std::chrono::duration_cast<std::chrono::microseconds>(
                           std::chrono::system_clock::now().time_since_epoch())
                           .count());
    if (!micros.ok()) return micros.status();
    list.set_since_unix_micros(*micros);
  }
  absl::StatusOr<std::optional<int64_t>> before =
      query->Integer("before", 0, std::numeric_limits<int64_t>::max());
  if (!before.ok()) return before.status();
  list.set_before_id(before->value_or(0));
  absl::StatusOr<std::optional<int64_t>> limit = query->Integer("limit");
  if (!limit.ok()) return limit.status();
  list.set_limit(static_cast<int32_t>(limit->value_or(0)));
  absl::StatusOr<v1::ListAuditResponse> audit =
      Call(&v1::PerceptualMemory::Stub::ListAudit, list, request);
  if (!audit.ok()) return audit.status();
  return Json(AuditToJson(*audit));
}

absl::StatusOr<ApiResponse> JsonApi::Review(const ApiRequest& request) const {
  absl::StatusOr<Query> query = Query::Check(request, {"answered", "limit"});
  if (!query.ok()) return query.status();
  v1::ListReviewRequest list;
  absl::StatusOr<std::optional<int64_t>> answered =
      query->Integer("answered", 0, 1);
  if (!answered.ok()) return answered.status();
  list.set_answered(answered->value_or(0) == 1);
  absl::StatusOr<std::optional<int64_t>> limit = query->Integer("limit");
  if (!limit.ok()) return limit.status();
  list.set_limit(static_cast<int32_t>(limit->value_or(0)));
  absl::StatusOr<v1::ListReviewResponse> review =
      Call(&v1::PerceptualMemory::Stub::ListReview, list, request);
  if (!review.ok()) return review.status();
  return Json(ReviewToJson(*review));
}

absl::StatusOr<ApiResponse> JsonApi::ReviewEntry(const ApiRequest& request,
                                                 std::string_view id) const {
  absl::StatusOr<Query> query = Query::Check(request, {});
  if (!query.ok()) return query.status();
  absl::StatusOr<int64_t> entry_id = ParsePathId("review entry id", id);
  if (!entry_id.ok()) return entry_id.status();
  v1::GetReviewEntryRequest get;
  get.set_entry_id(*entry_id);
  absl::StatusOr<v1::ReviewEntry> entry =
      Call(&v1::PerceptualMemory::Stub::GetReviewEntry, get, request);
  if (!entry.ok()) return entry.status();
  return Json(ReviewEntryToJson(*entry));
}

absl::StatusOr<ApiResponse> JsonApi::AnswerReview(const ApiRequest& request,
                                                  std::string_view id) const {
  absl::StatusOr<Query> query = Query::Check(request, {"action", "label"});
  if (!query.ok()) return query.status();
  absl::StatusOr<int64_t> entry_id = ParsePathId("review entry id", id);
  if (!entry_id.ok()) return entry_id.status();
  v1::AnswerReviewRequest answer;
  answer.set_entry_id(*entry_id);
  // The proto's own names, lower case and without their prefix (as
  // ReviewEntry.action answers them).
  const std::string action = query->Text("action").value_or("");
  v1::ReviewAction code = v1::REVIEW_ACTION_UNSPECIFIED;
  if (action != absl::AsciiStrToLower(action) ||
      !v1::ReviewAction_Parse(
          absl::StrCat("REVIEW_ACTION_", absl::AsciiStrToUpper(action)),
          &code) ||
      code == v1::REVIEW_ACTION_UNSPECIFIED) {
    return absl::InvalidArgumentError(
        absl::StrCat("action is '", action.substr(0, 32),
                     "'; it must be confirm, correct or skip"));
  }
  answer.set_action(code);
  answer.set_label(query->Text("label").value_or(""));
  absl::StatusOr<v1::AnswerReviewResponse> answered =
      Call(&v1::PerceptualMemory::Stub::AnswerReview, answer, request);
  if (!answered.ok()) return answered.status();
  return Json({{"instance_id", answered->instance_id()},
               {"memory_version", answered->memory_version()}});
}

absl::StatusOr<ApiResponse> JsonApi::Tokens(const ApiRequest& request) const {
  absl::StatusOr<Query> query = Query::Check(request, {});
  if (!query.ok()) return query.status();
  absl::StatusOr<v1::ListTokensResponse> tokens =
      Call(&v1::PerceptualMemory::Stub::ListTokens, v1::ListTokensRequest(),
           request);
  if (!tokens.ok()) return tokens.status();
  return Json(TokensToJson(*tokens));
}

absl::StatusOr<ApiResponse> JsonApi::AddToken(const ApiRequest& request) const {
  absl::StatusOr<Query> query =
      Query::Check(request, {"robot", "role", "expires_in_seconds",
                             "max_calls_in_flight", "max_calls_per_second"});
  if (!query.ok()) return query.status();
  absl::StatusOr<std::optional<int64_t>> expires =
      query->Integer("expires_in_seconds", std::numeric_limits<int64_t>::min(),
                     std::numeric_limits<int64_t>::max());
  if (!expires.ok()) return expires.status();
  absl::StatusOr<std::optional<int64_t>> in_flight =
      query->Integer("max_calls_in_flight");
  if (!in_flight.ok()) return in_flight.status();
  absl::StatusOr<std::optional<std::vector<double>>> rate =
      ParseNumbers(*query, "max_calls_per_second", 1, "a number");
  if (!rate.ok()) return rate.status();
  v1::AddTokenRequest add;
  add.set_robot_id(query->Text("robot").value_or(""));
  add.set_role(query->Text("role").value_or(""));
  add.set_expires_in_seconds(expires->value_or(0));
  if (*in_flight)
    add.set_max_calls_in_flight(static_cast<int32_t>(**in_flight));
  if (*rate) add.set_max_calls_per_second((**rate)[0]);
  absl::StatusOr<v1::AddTokenResponse> added =
      Call(&v1::PerceptualMemory::Stub::AddToken, add, request);
  if (!added.ok()) return added.status();
  nlohmann::json out = TokenToJson(added->info());
  out["token"] = added->token();
  return Json(std::move(out));
}

absl::StatusOr<ApiResponse> JsonApi::RevokeToken(const ApiRequest& request,
                                                 std::string_view robot) const {
  absl::StatusOr<Query> query = Query::Check(request, {});
  if (!query.ok()) return query.status();
  v1::RevokeTokenRequest revoke;
  revoke.set_robot_id(std::string(robot));
  absl::StatusOr<v1::RevokeTokenResponse> revoked =
      Call(&v1::PerceptualMemory::Stub::RevokeToken, revoke, request);
  if (!revoked.ok()) return revoked.status();
  return Json({{"robot_id", std::string(robot)},
               {"revoked_count", revoked->revoked_count()}});
}

absl::StatusOr<ApiResponse> JsonApi::Info(const ApiRequest& request) const {
  absl::StatusOr<Query> query = Query::Check(request, {});
  if (!query.ok()) return query.status();
  absl::StatusOr<v1::GetMemoryInfoResponse> info =
      Call(&v1::PerceptualMemory::Stub::GetMemoryInfo,
           v1::GetMemoryInfoRequest(), request);
  if (!info.ok()) return info.status();
  return Json(InfoToJson(*info));
}

absl::StatusOr<ApiResponse> JsonApi::Categories(
    const ApiRequest& request) const {
  absl::StatusOr<Query> query = Query::Check(request, {"min_memory_version"});
  if (!query.ok()) return query.status();
  v1::ListCategoriesRequest list;
  if (absl::Status version = query->MinVersion(list); !version.ok()) {
    return version;
  }
  absl::StatusOr<v1::ListCategoriesResponse> categories =
      Call(&v1::PerceptualMemory::Stub::ListCategories, list, request);
  if (!categories.ok()) return categories.status();
  return Json(CategoriesToJson(*categories));
}

absl::StatusOr<ApiResponse> JsonApi::Forget(const ApiRequest& request,
                                            std::string_view name) const {
  absl::StatusOr<Query> query = Query::Check(request, {});
  if (!query.ok()) return query.status();
  v1::ForgetCategoryRequest forget;
  forget.set_name(std::string(name));
  absl::StatusOr<v1::ForgetCategoryResponse> forgotten =
      Call(&v1::PerceptualMemory::Stub::ForgetCategory, forget, request);
  if (!forgotten.ok()) return forgotten.status();
  return Json({{"deleted_count", forgotten->deleted_count()},
               {"memory_version", forgotten->memory_version()}});
}

absl::StatusOr<ApiResponse> JsonApi::Instances(
    const ApiRequest& request) const {
  absl::StatusOr<Query> query = Query::Check(
      request,
      {"category", "robot", "page_size", "page_token", "min_memory_version"});
  if (!query.ok()) return query.status();
  v1::ListInstancesRequest list;
  list.set_category(query->Text("category").value_or(""));
  list.set_robot_id(query->Text("robot").value_or(""));
  list.set_page_token(query->Text("page_token").value_or(""));
  absl::StatusOr<std::optional<int64_t>> page_size =
      query->Integer("page_size");
  if (!page_size.ok()) return page_size.status();
  list.set_page_size(static_cast<int32_t>(page_size->value_or(0)));
  if (absl::Status version = query->MinVersion(list); !version.ok()) {
    return version;
  }
  absl::StatusOr<v1::ListInstancesResponse> instances =
      Call(&v1::PerceptualMemory::Stub::ListInstances, list, request);
  if (!instances.ok()) return instances.status();
  return Json(InstancesToJson(*instances));
}

absl::StatusOr<ApiResponse> JsonApi::Sightings(
    const ApiRequest& request) const {
  absl::StatusOr<Query> query = Query::Check(
      request, {"label", "robot", "frame", "since", "until", "limit"});
  if (!query.ok()) return query.status();
  v1::FindObjectsRequest find;
  find.set_label(query->Text("label").value_or(""));
  find.set_robot_id(query->Text("robot").value_or(""));
  find.set_frame(query->Text("frame").value_or(""));
  for (auto [name, set] :
       {std::pair{"since", &v1::FindObjectsRequest::set_since},
        {"until", &v1::FindObjectsRequest::set_until}}) {
    absl::StatusOr<std::optional<std::vector<double>>> seconds =
        ParseNumbers(*query, name, 1, "a number");
    if (!seconds.ok()) return seconds.status();
    if (*seconds) (find.*set)((**seconds)[0]);
  }
  absl::StatusOr<std::optional<int64_t>> limit = query->Integer("limit");
  if (!limit.ok()) return limit.status();
  find.set_limit(static_cast<int32_t>(limit->value_or(0)));
  absl::StatusOr<v1::FindObjectsResponse> found =
      Call(&v1::PerceptualMemory::Stub::FindObjects, find, request);
  if (!found.ok()) return found.status();
  return Json(SightingsToJson(*found));
}

absl::StatusOr<ApiResponse> JsonApi::Instance(const ApiRequest& request,
                                              std::string_view id) const {
  absl::StatusOr<Query> query = Query::Check(request, {"min_memory_version"});
  if (!query.ok()) return query.status();
  absl::StatusOr<int64_t> instance_id = ParsePathId("instance id", id);
  if (!instance_id.ok()) return instance_id.status();
  v1::GetInstanceRequest get;
  get.set_instance_id(*instance_id);
  get.set_include_cloud(true);
  if (absl::Status version = query->MinVersion(get); !version.ok()) {
    return version;
  }
  absl::StatusOr<v1::Instance> instance =
      Call(&v1::PerceptualMemory::Stub::GetInstance, get, request);
  if (!instance.ok()) return instance.status();
  return Json(InstanceToJson(*instance));
}

absl::StatusOr<ApiResponse> JsonApi::Delete(const ApiRequest& request,
                                            std::string_view id) const {
  absl::StatusOr<Query> query = Query::Check(request, {});
  if (!query.ok()) return query.status();
  absl::StatusOr<int64_t> instance_id = ParsePathId("instance id", id);
  if (!instance_id.ok()) return instance_id.status();
  v1::DeleteInstanceRequest remove;
  remove.set_instance_id(*instance_id);
  absl::StatusOr<v1::DeleteInstanceResponse> removed =
      Call(&v1::PerceptualMemory::Stub::DeleteInstance, remove, request);
  if (!removed.ok()) return removed.status();
  return Json({{"memory_version", removed->memory_version()}});
}

absl::StatusOr<ApiResponse> JsonApi::Recognize(
    const ApiRequest& request) const {
  absl::StatusOr<Query> query =
      Query::Check(request, {"top_k", "min_memory_version"});
  if (!query.ok()) return query.status();
  v1::RecognizeRequest recognize;
  absl::StatusOr<std::optional<int64_t>> top_k = query->Integer("top_k");
  if (!top_k.ok()) return top_k.status();
  if (*top_k) recognize.set_top_k(static_cast<int32_t>(**top_k));
  if (absl::Status version = query->MinVersion(recognize); !version.ok()) {
    return version;
  }
  absl::StatusOr<v1::PointCloud> cloud =
      CloudFromBody(request.body, request.content_type);
  if (!cloud.ok()) return cloud.status();
  *recognize.mutable_cloud() = *std::move(cloud);
  absl::StatusOr<v1::RecognizeResponse> recognition =
      Call(&v1::PerceptualMemory::Stub::Recognize, recognize, request);
  if (!recognition.ok()) return recognition.status();
  return Json(RecognitionToJson(*recognition));
}

namespace {

// The query parameters a frame's request takes (top_k, min_memory_version,
// include_points, and each field of v1::SceneOptions, named by its
// descriptor), after `more` of the route's own.
std::vector<std::string_view> SceneQueryNames(
    std::vector<std::string_view> more) {
  std::vector<std::string_view> takes = std::move(more);
  for (std::string_view name :
       {"top_k", "min_memory_version", "include_points"}) {
    takes.push_back(name);
  }
  const google::protobuf::Descriptor& fields = *v1::SceneOptions::descriptor();
  for (int f = 0; f < fields.field_count(); ++f) {
    takes.push_back(fields.field(f)->name());
  }
  return takes;
}

absl::Status ParseBool(const Query& query, const std::string& name,
                       bool& value) {
  std::optional<std::string> text = query.Text(name);
  if (!text) return absl::OkStatus();
  if (*text != "true" && *text != "false") {
    return absl::InvalidArgumentError(absl::StrCat(
        name, " is '", text->substr(0, 40), "'; it must be true or false"));
  }
  value = *text == "true";
  return absl::OkStatus();
}

// A frame's request from its body and the query (SceneQueryNames): the
// scene options may come as query parameters of their own names beside a
// .pcd body, e.g. ?cluster_tolerance=0.03&up=0,-1,0.
absl::StatusOr<v1::RecognizeSceneRequest> SceneRequest(
    const ApiRequest& request, const Query& query) {
  absl::StatusOr<v1::RecognizeSceneRequest> scene =
      SceneFromBody(request.body, request.content_type);
  if (!scene.ok()) return scene.status();
  absl::StatusOr<std::optional<int64_t>> top_k = query.Integer("top_k");
  if (!top_k.ok()) return top_k.status();
  if (*top_k) scene->set_top_k(static_cast<int32_t>(**top_k));
  if (absl::Status version = query.MinVersion(*scene); !version.ok()) {
    return version;
  }
  bool include_points = scene->include_points();
  if (absl::Status ok = ParseBool(query, "include_points", include_points);
      !ok.ok()) {
    return ok;
  }
  scene->set_include_points(include_points);
  const google::protobuf::Descriptor& fields = *v1::SceneOptions::descriptor();
  json options = json::object();
  for (int f = 0; f < fields.field_count(); ++f) {
    const std::string& name = fields.field(f)->name();
    if (!query.Text(name)) continue;
    if (name == "up") {
      absl::StatusOr<std::optional<std::vector<double>>> up =
          ParseNumbers(query, name, 3, "three numbers X,Y,Z");
      if (!up.ok()) return up.status();
      options["up"] = {{"x", (**up)[0]}, {"y", (**up)[1]}, {"z", (**up)[2]}};
    } else if (fields.field(f)->cpp_type() ==
               google::protobuf::FieldDescriptor::CPPTYPE_BOOL) {
      bool on = false;
      if (absl::Status ok = ParseBool(query, name, on); !ok.ok()) return ok;
      options[name] = on;
    } else {
      absl::StatusOr<std::optional<std::vector<double>>> value =
          ParseNumbers(query, name, 1, "a number");
      if (!value.ok()) return value.status();
      options[name] = (**value)[0];
    }
  }
  if (!options.empty()) {
    absl::StatusOr<v1::SceneOptions> given = SceneOptionsFromJson(options);
    if (!given.ok()) return given.status();
    scene->mutable_options()->MergeFrom(*given);
  }
  return scene;
}

}  // namespace

absl::StatusOr<ApiResponse> JsonApi::RecognizeScene(
    const ApiRequest& request) const {
  absl::StatusOr<Query> query = Query::Check(request, SceneQueryNames({}));
  if (!query.ok()) return query.status();
  absl::StatusOr<v1::RecognizeSceneRequest> scene =
      SceneRequest(request, *query);
  if (!scene.ok()) return scene.status();
  absl::StatusOr<v1::RecognizeSceneResponse> recognized =
      Call(&v1::PerceptualMemory::Stub::RecognizeScene, *scene, request);
  if (!recognized.ok()) return recognized.status();
  return JsonOrFrame(request, SceneToJson(*recognized), scene->cloud(),
                     scene->width(), scene->height());
}

absl::StatusOr<ApiResponse> JsonApi::Sessions(const ApiRequest& request) const {
  absl::StatusOr<Query> query = Query::Check(request, {"robot"});
  if (!query.ok()) return query.status();
  v1::ListSessionsRequest list;
  list.set_robot_id(query->Text("robot").value_or(""));
  absl::StatusOr<v1::ListSessionsResponse> sessions =
      Call(&v1::PerceptualMemory::Stub::ListSessions, list, request);
  if (!sessions.ok()) return sessions.status();
  return Json(SessionsToJson(*sessions));
}

absl::StatusOr<ApiResponse> JsonApi::SessionFrame(
    const ApiRequest& request) const {
  absl::StatusOr<Query> query =
      Query::Check(request, {"robot", "session", "after_frame", "points"});
  if (!query.ok()) return query.status();
  v1::GetSessionRequest get;
  get.set_robot_id(query->Text("robot").value_or(""));
  get.set_session(query->Text("session").value_or(""));
  absl::StatusOr<std::optional<int64_t>> after =
      query->Integer("after_frame", 0, std::numeric_limits<int64_t>::max());
  if (!after.ok()) return after.status();
  if (*after) get.set_after_frame(static_cast<uint64_t>(**after));
  bool points = false;
  if (absl::Status ok = ParseBool(*query, "points", points); !ok.ok()) {
    return ok;
  }
  get.set_include_cloud(points);
  absl::StatusOr<v1::GetSessionResponse> session =
      Call(&v1::PerceptualMemory::Stub::GetSession, get, request);
  if (!session.ok()) return session.status();
  return JsonOrFrame(request, SessionToJson(*session), session->cloud(),
                     static_cast<uint32_t>(session->cloud().xyz_size() / 3), 1);
}

absl::StatusOr<ApiResponse> JsonApi::Track(const ApiRequest& request) const {
  absl::StatusOr<Query> query = Query::Check(
      request, SceneQueryNames({"session", "stamp", "frame_id", "fixed_frame",
                                "position", "orientation"}));
  if (!query.ok()) return query.status();
  v1::TrackFrameRequest track;
  track.set_session(query->Text("session").value_or(""));
  absl::StatusOr<std::optional<std::vector<double>>> stamp =
      ParseNumbers(*query, "stamp", 1, "seconds");
  if (!stamp.ok()) return stamp.status();
  if (stamp->has_value()) {
    track.set_stamp((**stamp)[0]);
  } else {
    // A frame's stamp is when it arrived unless the client says.
    track.set_stamp(std::chrono::duration<double>(
                        std::chrono::system_clock::now().time_since_epoch())
                        .count());
  }
  track.set_frame_id(query->Text("frame_id").value_or(""));
  track.set_fixed_frame(query->Text("fixed_frame").value_or(""));
  absl::StatusOr<std::optional<std::vector<double>>> position =
      ParseNumbers(*query, "position", 3, "three numbers X,Y,Z (metres)");
  if (!position.ok()) return position.status();
  absl::StatusOr<std::optional<std::vector<double>>> orientation = ParseNumbers(
      *query, "orientation", 4, "four numbers X,Y,Z,W (a unit quaternion)");
  if (!orientation.ok()) return orientation.status();
  if (position->has_value() != orientation->has_value()) {
    return absl::InvalidArgumentError(
        "position and orientation make the camera's pose: give both or "
        "neither");
  }
  if (position->has_value()) {
    v1::Pose& pose = *track.mutable_camera_pose();
    pose.mutable_position()->set_x(static_cast<float>((**position)[0]));
    pose.mutable_position()->set_y(static_cast<float>((**position)[1]));
    pose.mutable_position()->set_z(static_cast<float>((**position)[2]));
    pose.mutable_orientation()->set_x(static_cast<float>((**orientation)[0]));
    pose.mutable_orientation()->set_y(static_cast<float>((**orientation)[1]));
    pose.mutable_orientation()->set_z(static_cast<float>((**orientation)[2]));
    pose.mutable_orientation()->set_w(static_cast<float>((**orientation)[3]));
  }
  absl::StatusOr<v1::RecognizeSceneRequest> scene =
      SceneRequest(request, *query);
  if (!scene.ok()) return scene.status();
  *track.mutable_scene() = *std::move(scene);
  absl::StatusOr<v1::TrackFrameResponse> tracked =
      Call(&v1::PerceptualMemory::Stub::TrackFrame, track, request);
  if (!tracked.ok()) return tracked.status();
  return JsonOrFrame(request, TrackFrameToJson(*tracked), track.scene().cloud(),
                     track.scene().width(), track.scene().height());
}

absl::StatusOr<ApiResponse> JsonApi::Teach(const ApiRequest& request) const {
  absl::StatusOr<Query> query = Query::Check(request, {"label"});
  if (!query.ok()) return query.status();
  absl::StatusOr<std::string> label = query->Label("/v1/teach");
  if (!label.ok()) return label.status();
  absl::StatusOr<v1::PointCloud> cloud =
      CloudFromBody(request.body, request.content_type);
  if (!cloud.ok()) return cloud.status();
  v1::TeachRequest teach;
  teach.set_label(*label);
  *teach.mutable_cloud() = *std::move(cloud);
  absl::StatusOr<v1::TeachResponse> taught =
      Call(&v1::PerceptualMemory::Stub::Teach, teach, request);
  if (!taught.ok()) return taught.status();
  return Json({{"instance_id", taught->instance_id()},
               {"memory_version", taught->memory_version()}});
}

absl::StatusOr<ApiResponse> JsonApi::Correct(const ApiRequest& request) const {
  absl::StatusOr<Query> query = Query::Check(
      request,
      {"label", "recognition_id", "session", "track_id", "views", "robot"});
  if (!query.ok()) return query.status();
  absl::StatusOr<std::string> label = query->Label("/v1/correct");
  if (!label.ok()) return label.status();
  v1::CorrectRequest correct;
  correct.set_label(*label);
  absl::StatusOr<std::optional<int64_t>> track_id =
      query->Integer("track_id", 1, std::numeric_limits<int64_t>::max());
  if (!track_id.ok()) return track_id.status();
  absl::StatusOr<std::optional<int64_t>> views = query->Integer("views");
  if (!views.ok()) return views.status();
  const std::optional<std::string> session = query->Text("session");
  if (session.has_value() != track_id->has_value() ||
      ((views->has_value() || query->Text("robot")) && !session.has_value())) {
    return absl::InvalidArgumentError(
        "session and track_id name a tracked object together (views and "
        "robot with them)");
  }
  if (session) {
    if (!request.body.empty() || query->Text("recognition_id")) {
      return absl::InvalidArgumentError(
          "give a track, a recognition_id or a cloud in the body, one of them");
    }
    correct.mutable_track()->set_session(*session);
    correct.mutable_track()->set_track_id(**track_id);
    correct.mutable_track()->set_robot_id(query->Text("robot").value_or(""));
    if (*views)
      correct.mutable_track()->set_views(static_cast<int32_t>(**views));
  } else if (std::optional<std::string> id = query->Text("recognition_id")) {
    if (!request.body.empty()) {
      return absl::InvalidArgumentError(
          "give recognition_id or a cloud in the body, not both");
    }
    correct.set_recognition_id(*id);
  } else {
    absl::StatusOr<v1::PointCloud> cloud =
        CloudFromBody(request.body, request.content_type);
    if (!cloud.ok()) return cloud.status();
    *correct.mutable_cloud() = *std::move(cloud);
  }
  absl::StatusOr<v1::CorrectResponse> corrected =
      Call(&v1::PerceptualMemory::Stub::Correct, correct, request);
  if (!corrected.ok()) return corrected.status();
  json answer = {{"instance_id", corrected->instance_id()},
                 {"memory_version", corrected->memory_version()}};
  if (corrected->instance_ids_size() > 0) {
    answer["instance_ids"] = std::vector<int64_t>(
        corrected->instance_ids().begin(), corrected->instance_ids().end());
  }
  return Json(std::move(answer));
}

absl::StatusOr<ApiResponse> JsonApi::Decode(const ApiRequest& request) const {
  if (authorize_) {
    if (absl::Status allowed = authorize_(request.authorization);
        !allowed.ok()) {
      return allowed;
    }
  }
  absl::StatusOr<Query> query = Query::Check(request, {});
  if (!query.ok()) return query.status();
  absl::StatusOr<v1::PointCloud> cloud =
      CloudFromBody(request.body, request.content_type);
  if (!cloud.ok()) return cloud.status();
  if (AcceptsFrame(request)) {
    return JsonOrFrame(request,
                       {{"point_count", cloud->xyz_size() / 3},
                        {"frame_id", cloud->frame_id()}},
                       *cloud, 0, 0);
  }
  json body = CloudToJson(*cloud);
  body["point_count"] = cloud->xyz_size() / 3;
  return Json(body);
}

}  // namespace objmem::http
