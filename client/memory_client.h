#ifndef OBJMEM_CLIENT_MEMORY_CLIENT_H_
#define OBJMEM_CLIENT_MEMORY_CLIENT_H_

// The client room: the C++ client library of objmem-server. It may use the
// generated objmem.v1 code, gRPC and the cloud room only: a program that
// talks to the server links no PCL, Eigen or SQLite.

#include <grpcpp/channel.h>

#include <atomic>
#include <chrono>
#include <memory>
#include <optional>
#include <string>

#include "absl/status/statusor.h"
#include "cloud/point_cloud.h"
#include "cloud/scene_cloud.h"
#include "objmem/v1/perceptual_memory.grpc.pb.h"

namespace objmem::client {

// How a client proves whom it speaks for and checks whom it talks to.
struct ClientCredentials {
  // A bearer token (objmem-server token add), sent as metadata
  // "authorization: Bearer TOKEN"; empty: none.
  std::string token;
  // PEM CA certificates that signed the server's certificate: the channel
  // then uses TLS. Empty: plaintext, which servers accept on loopback only.
  std::string tls_ca_pem;
  // PEM certificate chain and key presented to a server that verifies
  // clients (--tls-client-ca); empty: none.
  std::string tls_cert_pem;
  std::string tls_key_pem;
};

// The PEM text of the CA file at `path` (the CLI's --tls-ca, the bridge's
// ~tls_ca), for ClientCredentials::tls_ca_pem. A file that cannot be read,
// or is empty, is INVALID_ARGUMENT naming it: never an empty CA, which
// would mean plaintext.
absl::StatusOr<std::string> ReadTlsCa(const std::string& path);

// A token's own limits on its robot's share of the server, in place of the
// server's --max-calls-in-flight and --max-calls-per-second (unset: the
// server's; 0: no limit).
struct TokenLimits {
  std::optional<int> max_calls_in_flight = std::nullopt;
  std::optional<double> max_calls_per_second = std::nullopt;
};

// A typed client of objmem-server: one server, or several replicas of one
// memory. Every call sends the robot id (metadata x-robot-id) and a
// deadline, and returns the server's status as an absl::Status with the same
// code and message. Thread-safe: calls may be made from many threads at once
// over the one channel. Clients of one robot id in a process share one
// connection per server; different robots' never do, so one robot's burst
// never queues on the wire in front of another's.
//
// Several replicas: the address may name several servers,
// "ipv4:127.0.0.1:50051,127.0.0.1:50052", or a DNS name with several
// addresses; calls are spread over them by gRPC's round_robin policy, which
// routes around a failed one. Session consistency: the client remembers the
// highest memory_version its writes were answered with and sends it as
// min_memory_version with every read, so it always reads its own writes,
// whichever replica answers.
class MemoryClient {
 public:
  // Connects lazily: a wrong address shows as Unavailable on the first call.
  MemoryClient(const std::string& address, std::string robot_id,
               std::chrono::milliseconds deadline = std::chrono::seconds(30),
               const ClientCredentials& credentials = {});

  // Waits until the server's health check reports SERVING; DeadlineExceeded
  // after `timeout`.
  absl::Status WaitUntilServing(std::chrono::milliseconds timeout);

  absl::StatusOr<int64_t> Teach(const std::string& label,
                                const PointCloud& cloud);
  // `top_k` unset: the server's default (one neighbour).
  absl::StatusOr<v1::RecognizeResponse> Recognize(
      const PointCloud& cloud, std::optional<int> top_k = std::nullopt);
  // The same calls with the view in its wire form: a PointCloud2 forwarded
  // field for field (its `ros` field), which the server decodes.
  absl::StatusOr<int64_t> Teach(const std::string& label, v1::PointCloud cloud);
  absl::StatusOr<v1::RecognizeResponse> Recognize(v1::RecognizeRequest request);
  // Every object on the table of a whole frame (organized frames keep
  // their width and height on the wire). `options` fields left unset take
  // the server's defaults. Each object's recognition_id works with
  // CorrectById.
  absl::StatusOr<v1::RecognizeSceneResponse> RecognizeScene(
      const SceneCloud& scene, const v1::SceneOptions& options = {},
      std::optional<int> top_k = std::nullopt, bool include_points = false);
  // The same with the request made by the caller (a PointCloud2 frame).
  absl::StatusOr<v1::RecognizeSceneResponse> RecognizeScene(
      v1::RecognizeSceneRequest request);
  // One frame of a tracking session (opened by its first frame). The
  // request's scene.min_memory_version is this client's memory_version()
  // unless it names one. For a stream, TrackScenes over stub().
  absl::StatusOr<v1::TrackFrameResponse> TrackFrame(
      v1::TrackFrameRequest request);
  // Where objects were last seen by the fleet's tracks, newest first.
  absl::StatusOr<v1::FindObjectsResponse> FindObjects(
      const v1::FindObjectsRequest& request);
  // The tracking sessions open on the replica (only `robot_id`'s when not
  // empty), and one session's latest frame, for watching it.
  absl::StatusOr<v1::ListSessionsResponse> ListSessions(
      const std::string& robot_id = "");
  absl::StatusOr<v1::GetSessionResponse> GetSession(
      const v1::GetSessionRequest& request);
  absl::StatusOr<int64_t> CorrectById(const std::string& label,
                                      const std::string& recognition_id);
  // Teaches a tracked object: up to `views` of its views (unset: the
  // server's default), all in one write; the response lists every
  // instance stored. The session is this client's robot's, or robot_id's.
  absl::StatusOr<v1::CorrectResponse> CorrectTrack(
      const std::string& label, const std::string& session, int64_t track_id,
      std::optional<int> views = std::nullopt,
      const std::string& robot_id = "");
  absl::StatusOr<int64_t> CorrectWithCloud(const std::string& label,
                                           const PointCloud& cloud);
  absl::StatusOr<v1::ListCategoriesResponse> ListCategories();
  absl::StatusOr<v1::ListInstancesResponse> ListInstances(
      const v1::ListInstancesRequest& request);
  absl::StatusOr<v1::Instance> GetInstance(int64_t id);
  absl::Status DeleteInstance(int64_t id);
  absl::StatusOr<int64_t> ForgetCategory(const std::string& name);
  absl::StatusOr<v1::GetMemoryInfoResponse> GetMemoryInfo();
  // A copy of the server's database at `destination`, a path on the
  // server's machine.
  absl::StatusOr<v1::BackupResponse> Backup(const std::string& destination);
  // The memory's tokens (an admin's token only).
  // expires_in_seconds 0: never; limits as TokenLimits says.
  absl::StatusOr<v1::AddTokenResponse> AddToken(const std::string& robot_id,
                                                const std::string& role,
                                                int64_t expires_in_seconds = 0,
                                                TokenLimits limits = {});
  absl::StatusOr<int64_t> RevokeToken(const std::string& robot_id);
  absl::StatusOr<v1::ListTokensResponse> ListTokens();
  // Who changed the memory and its tokens, newest first (the request's
  // limit 0: 100).
  absl::StatusOr<v1::ListAuditResponse> ListAudit(
      const v1::ListAuditRequest& request);
  // The review queue: its entries (the request's limit 0: 20), one with
  // its view, and a reviewer's answer (a confirm or correct is a write: its
  // version is read by this client's next reads).
  absl::StatusOr<v1::ListReviewResponse> ListReview(
      const v1::ListReviewRequest& request);
  absl::StatusOr<v1::ReviewEntry> GetReviewEntry(int64_t entry_id);
  absl::StatusOr<v1::AnswerReviewResponse> AnswerReview(
      int64_t entry_id, v1::ReviewAction action, const std::string& label = "");

  // The highest memory version this client's writes have been answered
  // with (0: none yet); its reads ask for at least this one.
  int64_t memory_version() const { return memory_version_->load(); }
  // Raises it, e.g. to a version another program wrote at.
  void SawMemoryVersion(int64_t version);

  // The raw stub, for streams and tests.
  v1::PerceptualMemory::Stub& stub() { return *stub_; }
  std::shared_ptr<grpc::Channel> channel() const { return channel_; }
  // A context carrying the robot id and the deadline.
  std::unique_ptr<grpc::ClientContext> NewContext() const;

 private:
  // A unary method of the stub.
  template <typename Request, typename Response>
  using Method = grpc::Status (v1::PerceptualMemory::Stub::*)(
      grpc::ClientContext*, const Request&, Response*);
  // Every call: a fresh context (NewContext), the method, its status
  // converted once (FromGrpcStatus).
  template <typename Request, typename Response>
  absl::StatusOr<Response> Call(Method<Request, Response> method,
                                const Request& request) const;
  // A read: a request with a min_memory_version names this client's
  // memory_version() unless it names one itself (read-your-writes).
  template <typename Request, typename Response>
  absl::StatusOr<Response> Read(Method<Request, Response> method,
                                Request request) const;
  // A write: its answer's memory_version is remembered (SawMemoryVersion).
  template <typename Request, typename Response>
  absl::StatusOr<Response> Write(Method<Request, Response> method,
                                 const Request& request);

  std::shared_ptr<grpc::Channel> channel_;
  std::unique_ptr<v1::PerceptualMemory::Stub> stub_;
  const std::string robot_id_;
  const std::chrono::milliseconds deadline_;
  const std::string authorization_;  // "Bearer TOKEN", or empty
  // Shared, so the client stays movable.
  std::shared_ptr<std::atomic<int64_t>> memory_version_ =
      std::make_shared<std::atomic<int64_t>>(0);
};

}  // namespace objmem::client

#endif  // OBJMEM_CLIENT_MEMORY_CLIENT_H_
