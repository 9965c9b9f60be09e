#include "client/memory_client.h"

#include <grpcpp/create_channel.h>
#include <grpcpp/security/credentials.h>

#include <fstream>
#include <sstream>
#include <thread>

#include "grpc/health/v1/health.grpc.pb.h"
#include "objmem/cloud_proto.h"
#include "objmem/status_conversion.h"

namespace objmem::client {

absl::StatusOr<std::string> ReadTlsCa(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  std::string pem = std::move(text).str();
  if (!in || pem.empty()) {
    return absl::InvalidArgumentError(path + " cannot be read, or is empty");
  }
  return pem;
}

MemoryClient::MemoryClient(const std::string& address, std::string robot_id,
                           std::chrono::milliseconds deadline,
                           const ClientCredentials& credentials)
    : robot_id_(std::move(robot_id)),
      deadline_(deadline),
      authorization_(
          credentials.token.empty() ? "" : "Bearer " + credentials.token) {
  grpc::ChannelArguments arguments;
  arguments.SetMaxReceiveMessageSize(64 << 20);
  arguments.SetMaxSendMessageSize(64 << 20);
  // Over every address the target resolves to (one replica each).
  arguments.SetLoadBalancingPolicyName("round_robin");
  // A connection of each robot's own: gRPC shares one connection among a
  // process's channels with equal arguments, and there one robot's bytes
  // (a burst of clouds) would queue in front of another's before any
  // server could take turns between them. Clients of one robot still share.
  arguments.SetString("objmem.robot_id", robot_id_);
  std::shared_ptr<grpc::ChannelCredentials> transport =
      grpc::InsecureChannelCredentials();
  if (!credentials.tls_ca_pem.empty()) {
    grpc::SslCredentialsOptions ssl;
    ssl.pem_root_certs = credentials.tls_ca_pem;
    ssl.pem_cert_chain = credentials.tls_cert_pem;
    ssl.pem_private_key = credentials.tls_key_pem;
    transport = grpc::SslCredentials(ssl);
  }
  channel_ = grpc::CreateCustomChannel(address, transport, arguments);
  stub_ = v1::PerceptualMemory::NewStub(channel_);
}

std::unique_ptr<grpc::ClientContext> MemoryClient::NewContext() const {
  auto context = std::make_unique<grpc::ClientContext>();
  context->AddMetadata("x-robot-id", robot_id_);
  if (!authorization_.empty()) {
    context->AddMetadata("authorization", authorization_);
  }
  context->set_deadline(std::chrono::system_clock::now() + deadline_);
  return context;
}

void MemoryClient::SawMemoryVersion(int64_t version) {
  int64_t seen = memory_version_->load();
  while (version > seen &&
         !memory_version_->compare_exchange_weak(seen, version)) {
  }
}

absl::Status MemoryClient::WaitUntilServing(std::chrono::milliseconds timeout) {
  auto health = grpc::health::v1::Health::NewStub(channel_);
  const auto until = std::chrono::steady_clock::now() + timeout;
  absl::Status last = absl::DeadlineExceededError("server not serving yet");
  while (std::chrono::steady_clock::now() < until) {
    grpc::ClientContext context;
    context.set_deadline(std::chrono::system_clock::now() +
                         std::chrono::milliseconds(500));
    grpc::health::v1::HealthCheckRequest request;
    request.set_service("objmem.v1.PerceptualMemory");
    grpc::health::v1::HealthCheckResponse response;
    const grpc::Status status = health->Check(&context, request, &response);
    if (status.ok() &&
        response.status() == grpc::health::v1::HealthCheckResponse::SERVING) {
      return absl::OkStatus();
    }
    last = status.ok()
               ? absl::UnavailableError("server is NOT_SERVING (loading)")
               : FromGrpcStatus(status);
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return absl::DeadlineExceededError(
      std::string("server not serving within the timeout: ") +
      std::string(last.message()));
}

template <typename Request, typename Response>
absl::StatusOr<Response> MemoryClient::Call(Method<Request, Response> method,
                                            const Request& request) const {
  Response response;
  const grpc::Status status =
      (stub_.get()->*method)(NewContext().get(), request, &response);
  if (!status.ok()) return FromGrpcStatus(status);
  return response;
}

template <typename Request, typename Response>
absl::StatusOr<Response> MemoryClient::Read(Method<Request, Response> method,
                                            Request request) const {
  if constexpr (requires { request.has_min_memory_version(); }) {
    if (!request.has_min_memory_version() && memory_version() > 0) {
      request.set_min_memory_version(memory_version());
    }
  }
  return Call(method, request);
}

template <typename Request, typename Response>
absl::StatusOr<Response> MemoryClient::Write(Method<Request, Response> method,
                                             const Request& request) {
  absl::StatusOr<Response> response = Call(method, request);
  if (response.ok()) SawMemoryVersion(response->memory_version());
  return response;
}

absl::StatusOr<int64_t> MemoryClient::Teach(const std::string& label,
                                            const PointCloud& cloud) {
  return Teach(label, CloudToProto(cloud));
}

absl::StatusOr<int64_t> MemoryClient::Teach(const std::string& label,
                                            v1::PointCloud cloud) {
  v1::TeachRequest request;
  request.set_label(label);
  *request.mutable_cloud() = std::move(cloud);
  absl::StatusOr<v1::TeachResponse> response =
      Write(&v1::PerceptualMemory::Stub::Teach, request);
  if (!response.ok()) return response.status();
  return response->instance_id();
}

absl::StatusOr<v1::RecognizeResponse> MemoryClient::Recognize(
    const PointCloud& cloud, std::optional<int> top_k) {
  v1::RecognizeRequest request;
  *request.mutable_cloud() = CloudToProto(cloud);
  if (top_k) request.set_top_k(*top_k);
  return Recognize(std::move(request));
}

absl::StatusOr<v1::RecognizeResponse> MemoryClient::Recognize(
    v1::RecognizeRequest request) {
  return Read(&v1::PerceptualMemory::Stub::Recognize, std::move(request));
}

absl::StatusOr<v1::RecognizeSceneResponse> MemoryClient::RecognizeScene(
    const SceneCloud& scene, const v1::SceneOptions& options,
    std::optional<int> top_k, bool include_points) {
  v1::RecognizeSceneRequest request;
  *request.mutable_cloud() = CloudToProto(scene.points);
  if (scene.organized()) {
    request.set_width(scene.width);
    request.set_height(scene.height);
  }
  *request.mutable_options() = options;
  if (top_k) request.set_top_k(*top_k);
  request.set_include_points(include_points);
  return RecognizeScene(std::move(request));
}

absl::StatusOr<v1::RecognizeSceneResponse> MemoryClient::RecognizeScene(
    v1::RecognizeSceneRequest request) {
  return Read(&v1::PerceptualMemory::Stub::RecognizeScene, std::move(request));
}

absl::StatusOr<v1::TrackFrameResponse> MemoryClient::TrackFrame(
    v1::TrackFrameRequest request) {
  // Its reads wait for this client's writes as every read does (Read), on
  // the frame's own request.
  v1::RecognizeSceneRequest& scene = *request.mutable_scene();
  if (!scene.has_min_memory_version() && memory_version() > 0) {
    scene.set_min_memory_version(memory_version());
  }
  return Call(&v1::PerceptualMemory::Stub::TrackFrame, request);
}

absl::StatusOr<v1::FindObjectsResponse> MemoryClient::FindObjects(
    const v1::FindObjectsRequest& request) {
  return Call(&v1::PerceptualMemory::Stub::FindObjects, request);
}

absl::StatusOr<v1::ListSessionsResponse> MemoryClient::ListSessions(
    const std::string& robot_id) {
  v1::ListSessionsRequest request;
  request.set_robot_id(robot_id);
  return Call(&v1::PerceptualMemory::Stub::ListSessions, request);
}

absl::StatusOr<v1::GetSessionResponse> MemoryClient::GetSession(
    const v1::GetSessionRequest& request) {
  return Call(&v1::PerceptualMemory::Stub::GetSession, request);
}

absl::StatusOr<v1::CorrectResponse> MemoryClient::CorrectTrack(
    const std::string& label, const std::string& session, int64_t track_id,
    std::optional<int> views, const std::string& robot_id) {
  v1::CorrectRequest request;
  request.set_label(label);
  request.mutable_track()->set_session(session);
  request.mutable_track()->set_track_id(track_id);
  request.mutable_track()->set_robot_id(robot_id);
  if (views) request.mutable_track()->set_views(*views);
  return Write(&v1::PerceptualMemory::Stub::Correct, request);
}

absl::StatusOr<int64_t> MemoryClient::CorrectById(
    const std::string& label, const std::string& recognition_id) {
  v1::CorrectRequest request;
  request.set_label(label);
  request.set_recognition_id(recognition_id);
  absl::StatusOr<v1::CorrectResponse> response =
      Write(&v1::PerceptualMemory::Stub::Correct, request);
  if (!response.ok()) return response.status();
  return response->instance_id();
}

absl::StatusOr<int64_t> MemoryClient::CorrectWithCloud(
    const std::string& label, const PointCloud& cloud) {
  v1::CorrectRequest request;
  request.set_label(label);
  *request.mutable_cloud() = CloudToProto(cloud);
  absl::StatusOr<v1::CorrectResponse> response =
      Write(&v1::PerceptualMemory::Stub::Correct, request);
  if (!response.ok()) return response.status();
  return response->instance_id();
}

absl::StatusOr<v1::ListCategoriesResponse> MemoryClient::ListCategories() {
  return Read(&v1::PerceptualMemory::Stub::ListCategories,
              v1::ListCategoriesRequest());
}

absl::StatusOr<v1::ListInstancesResponse> MemoryClient::ListInstances(
    const v1::ListInstancesRequest& request) {
  return Read(&v1::PerceptualMemory::Stub::ListInstances, request);
}

absl::StatusOr<v1::Instance> MemoryClient::GetInstance(int64_t id) {
  v1::GetInstanceRequest request;
  request.set_instance_id(id);
  return Read(&v1::PerceptualMemory::Stub::GetInstance, std::move(request));
}

absl::Status MemoryClient::DeleteInstance(int64_t id) {
  v1::DeleteInstanceRequest request;
  request.set_instance_id(id);
  return Write(&v1::PerceptualMemory::Stub::DeleteInstance, request).status();
}

absl::StatusOr<int64_t> MemoryClient::ForgetCategory(const std::string& name) {
  v1::ForgetCategoryRequest request;
  request.set_name(name);
  absl::StatusOr<v1::ForgetCategoryResponse> response =
      Write(&v1::PerceptualMemory::Stub::ForgetCategory, request);
  if (!response.ok()) return response.status();
  return response->deleted_count();
}

absl::StatusOr<v1::GetMemoryInfoResponse> MemoryClient::GetMemoryInfo() {
  return Read(&v1::PerceptualMemory::Stub::GetMemoryInfo,
              v1::GetMemoryInfoRequest());
}

absl::StatusOr<v1::BackupResponse> MemoryClient::Backup(
    const std::string& destination) {
  v1::BackupRequest request;
  request.set_destination(destination);
  return Call(&v1::PerceptualMemory::Stub::Backup, request);
}

absl::StatusOr<v1::AddTokenResponse> MemoryClient::AddToken(
    const std::string& robot_id, const std::string& role,
    int64_t expires_in_seconds, TokenLimits limits) {
  v1::AddTokenRequest request;
  request.set_robot_id(robot_id);
  request.set_role(role);
  request.set_expires_in_seconds(expires_in_seconds);
  if (limits.max_calls_in_flight) {
    request.set_max_calls_in_flight(*limits.max_calls_in_flight);
  }
  if (limits.max_calls_per_second) {
    request.set_max_calls_per_second(*limits.max_calls_per_second);
  }
  return Call(&v1::PerceptualMemory::Stub::AddToken, request);
}

absl::StatusOr<int64_t> MemoryClient::RevokeToken(const std::string& robot_id) {
  v1::RevokeTokenRequest request;
  request.set_robot_id(robot_id);
  absl::StatusOr<v1::RevokeTokenResponse> revoked =
      Call(&v1::PerceptualMemory::Stub::RevokeToken, request);
  if (!revoked.ok()) return revoked.status();
  return revoked->revoked_count();
}

absl::StatusOr<v1::ListTokensResponse> MemoryClient::ListTokens() {
  return Call(&v1::PerceptualMemory::Stub::ListTokens, v1::ListTokensRequest());
}

absl::StatusOr<v1::ListAuditResponse> MemoryClient::ListAudit(
    const v1::ListAuditRequest& request) {
  return Call(&v1::PerceptualMemory::Stub::ListAudit, request);
}

absl::StatusOr<v1::ListReviewResponse> MemoryClient::ListReview(
    const v1::ListReviewRequest& request) {
  return Call(&v1::PerceptualMemory::Stub::ListReview, request);
}

absl::StatusOr<v1::ReviewEntry> MemoryClient::GetReviewEntry(int64_t entry_id) {
  v1::GetReviewEntryRequest request;
  request.set_entry_id(entry_id);
  return Call(&v1::PerceptualMemory::Stub::GetReviewEntry, request);
}

absl::StatusOr<v1::AnswerReviewResponse> MemoryClient::AnswerReview(
    int64_t entry_id, v1::ReviewAction action, const std::string& label) {
  v1::AnswerReviewRequest request;
  request.set_entry_id(entry_id);
  request.set_action(action);
  request.set_label(label);
  return Write(&v1::PerceptualMemory::Stub::AnswerReview, request);
}

}  // namespace objmem::client
