#ifndef OBJMEM_SERVER_PERCEPTUAL_MEMORY_SERVICE_H_
#define OBJMEM_SERVER_PERCEPTUAL_MEMORY_SERVICE_H_

#include <atomic>
#include <chrono>
#include <functional>
#include <memory>
#include <optional>
#include <string>

#include "memory/perceptual_memory.h"
#include "objmem/v1/perceptual_memory.grpc.pb.h"
#include "scene/scene_options.h"
#include "server/auth.h"
#include "server/blocking_executor.h"
#include "server/correct_forwarder.h"
#include "server/fair_queue.h"
#include "server/recognition_batcher.h"
#include "server/recognition_cache.h"
#include "server/review_collector.h"
#include "server/robot_admission.h"
#include "server/scene_recognizer.h"
#include "server/server_metrics.h"
#include "server/tracking_sessions.h"
#include "server/write_pipeline.h"
#include "storage/memory_store.h"
#include "storage/token_store.h"

namespace objmem::server {

class CallLog;

struct ServiceLimits {
  int max_points = 100'000;
  // A RecognizeScene frame: 1280 × 960 points.
  int max_scene_points = 1'228'800;
  // The largest frame as a PointCloud2 of PCL's 32-byte XYZRGB points
  // (1,228,800 × 32 = 39.3 MB), with room for the message around it.
  int max_message_bytes = 48 << 20;
  // How long a read naming a min_memory_version this replica has not
  // applied yet may wait for it (within the call's deadline).
  std::chrono::milliseconds max_catch_up{1000};
  // What a RecognizeScene request's unset options take.
  SceneOptions scene;
  // The tracking sessions' bounds, and what a session's unset options
  // take.
  SessionLimits sessions;
  TrackerOptions tracking;
  // Each robot's share of the server (RobotAdmission).
  AdmissionOptions admission = AdmissionOptions::ForThisMachine();
};

// The gRPC face of one perceptual memory: one handler per RPC, and
// RecognizeStream's reactor. Every call is admitted the same way (Admit:
// loading? credentials? role?; then a unary call its robot's share,
// RobotAdmission) and logged by a CallLog; then the handler
// validates the request, calls the memory (reads), the write pipeline
// (writes) or the SceneRecognizer (frames), and the CallLog converts their
// status with ToGrpcStatus. The tracking sessions have a room of their own
// beside SceneRecognizer (TrackingSessions), and only their handlers here.
//
// Threads (docs/ARCHITECTURE.md, "Threads"): no handler blocks gRPC's
// callback thread. A request's cloud is described where its cost allows:
// GOOD (a few microseconds) on the thread that handles the request, ESF and
// VFH (tens of milliseconds) on the describing executor's threads. A search
// runs where its description ended when no other search is under way, and
// on the batcher's thread otherwise (RecognitionBatcher); writes finish on
// the pipeline's thread, disk reads and backups on the blocking executor's,
// reads that wait for a memory version on AppliedVersion's; RAM-only reads
// finish at once. A scene (RecognizeScene: milliseconds of segmentation,
// then a description per object) is cut and described on the describing
// executor, its objects queued together for the batcher's thread. Until
// MarkReady(), every call is UNAVAILABLE.
class PerceptualMemoryService final
    : public v1::PerceptualMemory::CallbackService {
 public:
  PerceptualMemoryService(PerceptualMemory& memory, WritePipeline& pipeline,
                          storage::MemoryStore& store, RecognitionCache& cache,
                          ServerMetrics& metrics, storage::TokenStore* tokens,
                          AuthMode auth, CorrectForwarder& forwarder,
                          SightingRecorder& sightings,
                          storage::AuditTrail& audit, ReviewCollector& review,
                          storage::ReviewQueue& review_queue,
                          ServiceLimits limits);

  void MarkReady() { ready_ = true; }

  // Each robot's admitted and refused calls, for /metrics.
  const RobotAdmission& admission() const { return admission_; }
  const FairQueue& fair_queue() const { return fair_; }

  grpc::ServerUnaryReactor* Teach(grpc::CallbackServerContext* context,
                                  const v1::TeachRequest* request,
                                  v1::TeachResponse* response) override;
  grpc::ServerUnaryReactor* Recognize(grpc::CallbackServerContext* context,
                                      const v1::RecognizeRequest* request,
                                      v1::RecognizeResponse* response) override;
  grpc::ServerUnaryReactor* Correct(grpc::CallbackServerContext* context,
                                    const v1::CorrectRequest* request,
                                    v1::CorrectResponse* response) override;
  grpc::ServerUnaryReactor* RecognizeScene(
      grpc::CallbackServerContext* context,
      const v1::RecognizeSceneRequest* request,
      v1::RecognizeSceneResponse* response) override;
  grpc::ServerBidiReactor<v1::RecognizeRequest, v1::RecognizeStreamResponse>*
  RecognizeStream(grpc::CallbackServerContext* context) override;
  grpc::ServerUnaryReactor* TrackFrame(
      grpc::CallbackServerContext* context,
      const v1::TrackFrameRequest* request,
      v1::TrackFrameResponse* response) override;
  grpc::ServerBidiReactor<v1::TrackFrameRequest, v1::TrackFrameResponse>*
  TrackScenes(grpc::CallbackServerContext* context) override;
  grpc::ServerUnaryReactor* ListSessions(
      grpc::CallbackServerContext* context,
      const v1::ListSessionsRequest* request,
      v1::ListSessionsResponse* response) override;
  grpc::ServerUnaryReactor* GetSession(
      grpc::CallbackServerContext* context,
      const v1::GetSessionRequest* request,
      v1::GetSessionResponse* response) override;
  grpc::ServerUnaryReactor* FindObjects(
      grpc::CallbackServerContext* context,
      const v1::FindObjectsRequest* request,
      v1::FindObjectsResponse* response) override;
  grpc::ServerUnaryReactor* ListCategories(
      grpc::CallbackServerContext* context,
      const v1::ListCategoriesRequest* request,
      v1::ListCategoriesResponse* response) override;
  grpc::ServerUnaryReactor* ListInstances(
      grpc::CallbackServerContext* context,
      const v1::ListInstancesRequest* request,
      v1::ListInstancesResponse* response) override;
  grpc::ServerUnaryReactor* GetInstance(grpc::CallbackServerContext* context,
                                        const v1::GetInstanceRequest* request,
                                        v1::Instance* response) override;
  grpc::ServerUnaryReactor* DeleteInstance(
      grpc::CallbackServerContext* context,
      const v1::DeleteInstanceRequest* request,
      v1::DeleteInstanceResponse* response) override;
  grpc::ServerUnaryReactor* ForgetCategory(
      grpc::CallbackServerContext* context,
      const v1::ForgetCategoryRequest* request,
      v1::ForgetCategoryResponse* response) override;
  grpc::ServerUnaryReactor* GetMemoryInfo(
      grpc::CallbackServerContext* context,
      const v1::GetMemoryInfoRequest* request,
      v1::GetMemoryInfoResponse* response) override;
  grpc::ServerUnaryReactor* Backup(grpc::CallbackServerContext* context,
                                   const v1::BackupRequest* request,
                                   v1::BackupResponse* response) override;
  grpc::ServerUnaryReactor* AddToken(grpc::CallbackServerContext* context,
                                     const v1::AddTokenRequest* request,
                                     v1::AddTokenResponse* response) override;
  grpc::ServerUnaryReactor* RevokeToken(
      grpc::CallbackServerContext* context,
      const v1::RevokeTokenRequest* request,
      v1::RevokeTokenResponse* response) override;
  grpc::ServerUnaryReactor* ListTokens(
      grpc::CallbackServerContext* context,
      const v1::ListTokensRequest* request,
      v1::ListTokensResponse* response) override;
  grpc::ServerUnaryReactor* ListAudit(grpc::CallbackServerContext* context,
                                      const v1::ListAuditRequest* request,
                                      v1::ListAuditResponse* response) override;
  grpc::ServerUnaryReactor* ListReview(
      grpc::CallbackServerContext* context,
      const v1::ListReviewRequest* request,
      v1::ListReviewResponse* response) override;
  grpc::ServerUnaryReactor* GetReviewEntry(
      grpc::CallbackServerContext* context,
      const v1::GetReviewEntryRequest* request,
      v1::ReviewEntry* response) override;
  grpc::ServerUnaryReactor* AnswerReview(
      grpc::CallbackServerContext* context,
      const v1::AnswerReviewRequest* request,
      v1::AnswerReviewResponse* response) override;

  // Whether calls need a token now (Authenticator::State).
  const Authenticator& authenticator() const { return authenticator_; }

  // A stream's message, admitted as a unary call is (RobotAdmission, with
  // the stream's token's limits): `ticket` then holds its share until the
  // stream releases it once the message is answered; else ResourceExhausted
  // naming the robot and the limit, and `ticket` is left as it was.
  absl::Status AdmitMessage(const Caller& caller,
                            RobotAdmission::Ticket& ticket);

  // RecognizeAsync in `robot`'s turn (the fair queue), refused with
  // DeadlineExceeded when `deadline` passed while it waited. Shared by
  // Recognize and RecognizeStream.
  void RecognizeInTurn(const std::string& robot,
                       const v1::RecognizeRequest& request,
                       v1::RecognizeResponse& response,
                       std::chrono::system_clock::time_point deadline,
                       std::function<void(const absl::Status&)> done);

  // One recognition: wait for its min_memory_version, describe (see the
  // class comment), search (RecognitionBatcher), cache; then `done` with
  // the status, on any of those threads. `request` and `response` must stay
  // valid until then, and so must `robot` (the caller, whose
  // answer may be kept for review). A request's min_memory_version is
  // awaited until `deadline` at most.
  void RecognizeAsync(const std::string& robot,
                      const v1::RecognizeRequest& request,
                      v1::RecognizeResponse& response,
                      std::chrono::system_clock::time_point deadline,
                      std::function<void(const absl::Status&)> done);

  // One tracking frame of `robot` (TrackingSessions::Track, `stream` as
  // there): its top_k checked, its min_memory_version awaited until
  // `deadline` at most, then cut, described and tracked on the describing
  // executor; `done` with the status, on any of those threads. `request`
  // and `response` must stay valid until then. Shared by TrackFrame and
  // TrackScenes.
  void TrackAsync(const std::string& robot,
                  const v1::TrackFrameRequest& request, const void* stream,
                  v1::TrackFrameResponse& response,
                  std::chrono::system_clock::time_point deadline,
                  std::function<void(const absl::Status&)> done);
  TrackingSessions& sessions() { return sessions_; }

  ServerMetrics& metrics() { return metrics_; }

  // A request's cloud checked against the limits, prepared once and
  // described under the memory's options: the view and the cloud it came
  // from (which the server stores or caches). Runs on the calling thread.
  absl::StatusOr<RecognitionCache::Entry> DescribeRequestCloud(
      const v1::PointCloud& cloud) const;

  // Whether describing a view under the memory's options is too slow for a
  // gRPC callback thread (ESF, VFH), so DescribeThen moves it off.
  static bool DescribesOffThread(const RecognitionOptions& options);

  // The admission step every call takes: Unavailable while the memory
  // loads, then Authenticator::Authenticate for `rpc`.
  absl::StatusOr<Caller> Admit(const grpc::CallbackServerContext& context,
                               ServerMetrics::Rpc rpc) const;

 private:
  // Admit for a unary call, with its log; a refused call is already
  // finished (log->admitted() is false).
  std::shared_ptr<CallLog> Begin(grpc::CallbackServerContext& context,
                                 ServerMetrics::Rpc rpc);
  // GetInstance's part from the store (blocking): the instance's listing
  // row (the stored view's point count, a track's view's origin), and with
  // include_cloud the view.
  absl::Status AddStoredView(InstanceId id, bool include_cloud,
                             v1::Instance& response);
  using Described =
      std::function<void(absl::StatusOr<RecognitionCache::Entry>)>;
  // DescribeRequestCloud, then `then` with the result: on this thread for
  // GOOD, on the describing executor's for the slow descriptors.
  // `cloud` must stay valid until `then` runs.
  void DescribeThen(const v1::PointCloud& cloud, Described then);
  // Runs `work` in `robot`'s turn (fair_), which must end the turn with
  // fair_.Done(); unless the call's deadline passed while it waited: then
  // the turn ends at once and `expired` gets DeadlineExceeded, nothing done.
  void InTurn(const std::string& robot,
              std::chrono::system_clock::time_point deadline,
              std::function<void()> work,
              std::function<void(const absl::Status&)> expired);
  // DescribeThen in `robot`'s turn (InTurn): the slot is held while the
  // view is described and freed before `then` runs (a write's durable
  // commit holds none).
  void DescribeInTurn(const std::string& robot, const v1::PointCloud& cloud,
                      std::chrono::system_clock::time_point deadline,
                      Described then);
  // Stores a taught or corrected view as a new instance and answers its id
  // and memory version in `response` (a TeachResponse or CorrectResponse),
  // or finishes with why the view could not be described; finishes the call.
  template <typename Response>
  void InsertView(std::shared_ptr<CallLog> log, const std::string& label,
                  absl::StatusOr<RecognitionCache::Entry> entry,
                  LearningEvent event, Response* response);
  // Correct by a track: its views (TrackingSessions::ViewsToTeach) from
  // the cache, stored in one write (WritePipeline::InsertAll), then the
  // track taught; finishes the call.
  void CorrectTrack(std::shared_ptr<CallLog> log,
                    const v1::CorrectRequest& request,
                    v1::CorrectResponse& response);
  // A tracking frame's doubtful track for the review queue, with its
  // view from the recognition cache, when useful enough.
  void KeepDoubtfulTrack(const std::string& robot,
                         TrackingSessions::DoubtfulTrack track);
  // ListInstances once admitted and caught up.
  void ListInstancesFromStore(std::shared_ptr<CallLog> log,
                              const v1::ListInstancesRequest& request,
                              v1::ListInstancesResponse& response,
                              int page_size, InstanceId after);
  // Runs `then` once this replica has applied `min_version` (at once when
  // unset), or with Unavailable "replica behind" when it cannot within
  // limits_.max_catch_up and the call's deadline.
  void AfterVersion(std::chrono::system_clock::time_point deadline,
                    std::optional<int64_t> min_version,
                    std::function<void(absl::Status)> then);

  PerceptualMemory& memory_;
  // Searches on the describing thread while fewer than one a core search
  // there, else queued: at most that many callers' searches and one batch
  // at once, however many robots ask.
  RecognitionBatcher batcher_{memory_, RecognitionBatcher::Options{}};
  WritePipeline& pipeline_;
  storage::MemoryStore& store_;
  RecognitionCache& cache_;
  // Where tracks were seen: noted by the sessions, read by FindObjects.
  SightingRecorder& sightings_;
  // Who changed what, read by ListAudit.
  storage::AuditTrail& audit_;
  // The fleet's least certain answers: kept by Recognize, read and
  // answered by the review RPCs.
  ReviewCollector& review_;
  storage::ReviewQueue& review_queue_;
  const ServiceLimits limits_;
  RobotAdmission admission_{limits_.admission};
  // RecognizeScene once admitted and caught up, on the describing executor.
  SceneRecognizer scenes_{memory_, batcher_, cache_, limits_.max_scene_points,
                          limits_.scene};
  // TrackFrame and TrackScenes: each session's tracker, over scenes_.
  TrackingSessions sessions_{
      scenes_,
      sightings_,
      memory_.options(),
      limits_.sessions,
      limits_.tracking,
      [this](const std::string& robot, TrackingSessions::DoubtfulTrack track) {
        KeepDoubtfulTrack(robot, std::move(track));
      }};
  ServerMetrics& metrics_;
  // The token RPCs' store; null only under AuthMode::kOff without one.
  storage::TokenStore* const tokens_;
  const Authenticator authenticator_;
  CorrectForwarder& forwarder_;
  std::atomic<bool> ready_{false};
  // The calls that describe or search (Recognize, Teach and Correct with a
  // cloud, RecognizeScene, TrackFrame), robots in turn; a waiting call
  // starts on the describing executor.
  FairQueue fair_{
      static_cast<size_t>(limits_.admission.recognition_slots),
      [this](FairQueue::Task task) { describing_.Post(std::move(task)); }};
  // The slow descriptors (DescribesOffThread), one thread per core, and the
  // recognitions that waited their turn (FairQueue).
  // Declared last with blocking_: destroyed first, after the gRPC server has
  // finished every call.
  BlockingExecutor describing_;
  // Listings, point counts, backups and tokens, which read the disk.
  BlockingExecutor blocking_{2};
};

}  // namespace objmem::server

#endif  // OBJMEM_SERVER_PERCEPTUAL_MEMORY_SERVICE_H_
