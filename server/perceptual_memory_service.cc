#include "server/perceptual_memory_service.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <memory>
#include <thread>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "objmem/cloud_proto.h"
#include "objmem/status_conversion.h"
#include "recognition/build_info.h"
#include "recognition/cloud_validation.h"
#include "recognition/object_view.h"
#include "server/call_log.h"
#include "server/proto_conversion.h"
#include "tracking/tracker_options.h"

namespace objmem::server {
namespace {

// A request's robot_id field naming another robot's session, or the
// caller's own when empty.
absl::StatusOr<std::string> RobotOrCaller(const char* field,
                                          const std::string& given,
                                          const std::string& caller) {
  if (given.empty()) return caller;
  if (absl::Status valid = ValidateRobotId(field, given); !valid.ok()) {
    return valid;
  }
  return given;
}

constexpr int kDefaultPageSize = 100;
constexpr int kMaxPageSize = 1000;

// A read request's min_memory_version, when it has one.
template <typename Request>
std::optional<int64_t> MinVersion(const Request& request) {
  if (!request.has_min_memory_version()) return std::nullopt;
  return request.min_memory_version();
}

// A recognition request's top_k: the memory's default when unset, checked
// at the door, before anything is described.
template <typename Request>
absl::StatusOr<int> TopK(const Request& request) {
  const int top_k = request.has_top_k() ? request.top_k() : kDefaultNeighbours;
  if (absl::Status valid = ValidateTopK(top_k); !valid.ok()) return valid;
  return top_k;
}

// A robot's perception loop: read a request, answer it, read the next.
class RecognizeStreamReactor final
    : public grpc::ServerBidiReactor<v1::RecognizeRequest,
                                     v1::RecognizeStreamResponse> {
 public:
  RecognizeStreamReactor(PerceptualMemoryService& service, Caller caller)
      : service_(service),
        caller_(std::move(caller)),
        robot_(caller_.requester.robot_id) {
    StartRead(&request_);
  }

  void OnReadDone(bool ok) override {
    if (!ok) {
      spdlog::debug("rpc=RecognizeStream robot={} answered={}", robot_,
                    sequence_);
      Finish(grpc::Status::OK);
      return;
    }
    response_.Clear();
    response_.set_sequence(sequence_++);
    const auto start = std::chrono::steady_clock::now();
    auto answer = [this, start](const absl::Status& status) {
      ticket_.Release();
      service_.metrics().RecordCall(
          ServerMetrics::kRecognizeStream, status.code(),
          std::chrono::duration<double>(std::chrono::steady_clock::now() -
                                        start)
              .count());
      if (!status.ok()) {
        response_.clear_result();
        response_.set_code(static_cast<int32_t>(status.code()));
        response_.set_message(std::string(status.message()));
      }
      StartWrite(&response_);
    };
    if (absl::Status admitted = service_.AdmitMessage(caller_, ticket_);
        !admitted.ok()) {
      answer(admitted);
      return;
    }
    // No gRPC operation is pending until the answer's write, so the reactor
    // stays alive meanwhile.
    service_.RecognizeInTurn(robot_, request_, *response_.mutable_result(),
                             std::chrono::system_clock::time_point::max(),
                             std::move(answer));
  }

  void OnWriteDone(bool ok) override {
    if (!ok) {
      Finish(grpc::Status(grpc::StatusCode::CANCELLED, "the client went away"));
      return;
    }
    StartRead(&request_);
  }

  void OnDone() override { delete this; }

 private:
  PerceptualMemoryService& service_;
  const Caller caller_;
  const std::string robot_;
  RobotAdmission::Ticket ticket_;  // the message being answered
  v1::RecognizeRequest request_;
  v1::RecognizeStreamResponse response_;
  uint64_t sequence_ = 0;
};

// A robot camera's stream: one session for the stream's life, named by its
// first frame; read a frame, answer it, read the next.
class TrackScenesReactor final
    : public grpc::ServerBidiReactor<v1::TrackFrameRequest,
                                     v1::TrackFrameResponse> {
 public:
  TrackScenesReactor(PerceptualMemoryService& service, Caller caller)
      : service_(service),
        caller_(std::move(caller)),
        robot_(caller_.requester.robot_id) {
    StartRead(&request_);
  }

  void OnReadDone(bool ok) override {
    if (!ok) {
      spdlog::debug("rpc=TrackScenes robot={} session={} frames={}", robot_,
                    session_, frames_);
      Finish(grpc::Status::OK);
      return;
    }
    response_.Clear();
    ++frames_;
    if (session_.empty()) session_ = request_.session();
    if (request_.session().empty()) request_.set_session(session_);
    const auto start = std::chrono::steady_clock::now();
    auto answer = [this, start](const absl::Status& status) {
      ticket_.Release();
      service_.metrics().RecordCall(
          ServerMetrics::kTrackScenes, status.code(),
          std::chrono::duration<double>(std::chrono::steady_clock::now() -
                                        start)
              .count());
      if (!status.ok()) {
        response_.Clear();
        response_.set_session(request_.session());
        response_.set_code(static_cast<int32_t>(status.code()));
        response_.set_message(std::string(status.message()));
      }
      StartWrite(&response_);
    };
    if (request_.session() != session_) {
      answer(absl::InvalidArgumentError(absl::StrCat(
          "session is '", request_.session(), "' but this stream's is '",
          session_, "'; a stream carries one session")));
      return;
    }
    if (absl::Status admitted = service_.AdmitMessage(caller_, ticket_);
        !admitted.ok()) {
      answer(admitted);
      return;
    }
    // No gRPC operation is pending until the answer's write, so the reactor
    // stays alive meanwhile.
    service_.TrackAsync(robot_, request_, this, response_,
                        std::chrono::system_clock::time_point::max(),
                        std::move(answer));
  }

  void OnWriteDone(bool ok) override {
    if (!ok) {
      Finish(grpc::Status(grpc::StatusCode::CANCELLED, "the client went away"));
      return;
    }
    StartRead(&request_);
  }

  void OnDone() override {
    if (!session_.empty()) service_.sessions().Release(robot_, session_, this);
    delete this;
  }

 private:
  PerceptualMemoryService& service_;
  const Caller caller_;
  const std::string robot_;
  RobotAdmission::Ticket ticket_;  // the frame being answered
  std::string session_;
  v1::TrackFrameRequest request_;
  v1::TrackFrameResponse response_;
  uint64_t frames_ = 0;
};

// A reactor that fails a stream at once.
template <typename Request, typename Response>
class RefusedStream final : public grpc::ServerBidiReactor<Request, Response> {
 public:
  explicit RefusedStream(const absl::Status& status) {
    this->Finish(ToGrpcStatus(status));
  }
  void OnDone() override { delete this; }
};

}  // namespace

PerceptualMemoryService::PerceptualMemoryService(
    PerceptualMemory& memory, WritePipeline& pipeline,
    storage::MemoryStore& store, RecognitionCache& cache,
    ServerMetrics& metrics, storage::TokenStore* tokens, AuthMode auth,
    CorrectForwarder& forwarder, SightingRecorder& sightings,
    storage::AuditTrail& audit, ReviewCollector& review,
    storage::ReviewQueue& review_queue, ServiceLimits limits)
    : memory_(memory),
      pipeline_(pipeline),
      store_(store),
      cache_(cache),
      sightings_(sightings),
      audit_(audit),
      review_(review),
      review_queue_(review_queue),
      limits_(limits),
      metrics_(metrics),
      tokens_(tokens),
      authenticator_(tokens, auth),
      forwarder_(forwarder),
      describing_(std::max(1u, std::thread::hardware_concurrency())) {}

bool PerceptualMemoryService::DescribesOffThread(
    const RecognitionOptions& options) {
  return options.shape.kind != ShapeDescriptorKind::kGood;
}

void PerceptualMemoryService::DescribeThen(const v1::PointCloud& cloud,
                                           Described then) {
  if (!DescribesOffThread(memory_.options())) {
    then(DescribeRequestCloud(cloud));
    return;
  }
  describing_.Post([this, &cloud, then = std::move(then)] {
    then(DescribeRequestCloud(cloud));
  });
}

void PerceptualMemoryService::InTurn(
    const std::string& robot, std::chrono::system_clock::time_point deadline,
    std::function<void()> work,
    std::function<void(const absl::Status&)> expired) {
  fair_.Run(robot, [this, deadline, work = std::move(work),
                    expired = std::move(expired)] {
    if (deadline <= std::chrono::system_clock::now()) {
      fair_.Done();
      expired(absl::DeadlineExceededError(
          "the call's deadline passed while it waited its robot's turn"));
      return;
    }
    work();
  });
}

void PerceptualMemoryService::DescribeInTurn(
    const std::string& robot, const v1::PointCloud& cloud,
    std::chrono::system_clock::time_point deadline, Described then) {
  auto shared = std::make_shared<Described>(std::move(then));
  InTurn(
      robot, deadline,
      [this, &cloud, shared] {
        DescribeThen(
            cloud,
            [this, shared](absl::StatusOr<RecognitionCache::Entry> described) {
              fair_.Done();
              (*shared)(std::move(described));
            });
      },
      [shared](const absl::Status& expired) { (*shared)(expired); });
}

template <typename Response>
void PerceptualMemoryService::InsertView(
    std::shared_ptr<CallLog> log, const std::string& label,
    absl::StatusOr<RecognitionCache::Entry> entry, LearningEvent event,
    Response* response) {
  if (!entry.ok()) {
    log->Finish(entry.status());
    return;
  }
  pipeline_.Insert(
      label, std::move(entry->view), std::move(entry->cloud),
      Provenance{log->robot(), UnixMicros(), event}, log->requester(),
      [log, response](absl::StatusOr<WritePipeline::Written> written) {
        if (written.ok()) {
          response->set_instance_id(written->id);
          response->set_memory_version(written->version);
        }
        log->Finish(written.status());
      });
}

void PerceptualMemoryService::KeepDoubtfulTrack(
    const std::string& robot, TrackingSessions::DoubtfulTrack track) {
  if (!review_.Wanted(track.usefulness)) return;
  std::optional<RecognitionCache::Entry> view =
      cache_.Get(track.recognition_id);
  if (!view) return;
  storage::ReviewEntry entry;
  entry.robot_id = robot;
  entry.reason = storage::ReviewReason::kTrackDisagrees;
  entry.usefulness = track.usefulness;
  entry.label = std::move(track.label);
  entry.neighbours = ReviewCollector::NeighboursOf(track.neighbours);
  entry.key = std::move(track.key);
  entry.cloud = std::move(view->cloud);
  review_.Keep(std::move(entry));
}

void PerceptualMemoryService::CorrectTrack(std::shared_ptr<CallLog> log,
                                           const v1::CorrectRequest& request,
                                           v1::CorrectResponse& response) {
  const v1::TrackViews& track = request.track();
  const int count =
      track.has_views() ? track.views() : kDefaultTrackViewsTaught;
  if (count < 1 || count > kMaxTrackViewsTaught) {
    log->Finish(absl::InvalidArgumentError(absl::StrCat(
        "track.views is ", count, "; it must be 1 to ", kMaxTrackViewsTaught)));
    return;
  }
  // Whose session: the caller's, or the robot a person watching it names.
  absl::StatusOr<std::string> owner =
      RobotOrCaller("track.robot_id", track.robot_id(), log->robot());
  if (!owner.ok()) {
    log->Finish(owner.status());
    return;
  }
  absl::StatusOr<std::vector<ViewToTeach>> chosen =
      sessions_.ViewsToTeach(*owner, track.session(), track.track_id(), count);
  if (!chosen.ok()) {
    log->Finish(chosen.status());
    return;
  }
  std::vector<WritePipeline::NewView> views;
  for (const ViewToTeach& chosen_view : *chosen) {
    std::optional<RecognitionCache::Entry> entry =
        cache_.Get(chosen_view.view_ref);
    if (!entry) continue;
    views.push_back({std::move(entry->view), std::move(entry->cloud),
                     TrackOrigin{*owner, track.session(), track.track_id(),
                                 chosen_view.stamp}});
  }
  if (views.empty()) {
    log->Finish(absl::NotFoundError(absl::StrCat(
        "track ", track.track_id(), " of session ", track.session(),
        ": its views have left the recognition cache (--recognition-cache-"
        "size, --recognition-cache-ttl); teach it from a new frame")));
    return;
  }
  pipeline_.InsertAll(
      request.label(), std::move(views),
      Provenance{log->robot(), UnixMicros(), LearningEvent::kCorrect},
      log->requester(),
      [this, log, owner = *owner, &request,
       &response](absl::StatusOr<std::vector<WritePipeline::Written>> written) {
        if (!written.ok()) {
          log->Finish(written.status());
          return;
        }
        for (const WritePipeline::Written& one : *written) {
          response.add_instance_ids(one.id);
        }
        response.set_instance_id(written->front().id);
        response.set_memory_version(written->back().version);
        // Stored: the track says its label from the next frame on (a track
        // that ended meanwhile has nothing left to say).
        const absl::Status taught =
            sessions_.Taught(owner, request.track().session(),
                             request.track().track_id(), request.label());
        if (!taught.ok()) {
          spdlog::info("track {} of session {} ended before it was taught: {}",
                       request.track().track_id(), request.track().session(),
                       std::string(taught.message()));
        }
        log->Finish(absl::OkStatus());
      });
}

void PerceptualMemoryService::AfterVersion(
    std::chrono::system_clock::time_point deadline,
    std::optional<int64_t> min_version,
    std::function<void(absl::Status)> then) {
  if (!min_version || *min_version <= pipeline_.version().applied()) {
    then(absl::OkStatus());
    return;
  }
  // The write came through another replica: look at the log now rather than
  // at its notification.
  pipeline_.CatchUp();
  const auto call_left = std::chrono::duration_cast<std::chrono::milliseconds>(
      deadline - std::chrono::system_clock::now());
  const auto wait = std::min(limits_.max_catch_up, call_left);
  pipeline_.version().WhenApplied(
      *min_version, std::chrono::steady_clock::now() + wait, std::move(then));
}

absl::StatusOr<Caller> PerceptualMemoryService::Admit(
    const grpc::CallbackServerContext& context, ServerMetrics::Rpc rpc) const {
  if (!ready_) {
    return absl::UnavailableError(
        "the server is loading its memory (health NOT_SERVING); retry shortly");
  }
  return authenticator_.Authenticate(context.client_metadata(), rpc);
}

std::shared_ptr<CallLog> PerceptualMemoryService::Begin(
    grpc::CallbackServerContext& context, ServerMetrics::Rpc rpc) {
  auto log = std::make_shared<CallLog>(rpc, metrics_, context);
  absl::StatusOr<Caller> caller = Admit(context, rpc);
  if (!caller.ok()) {
    log->Finish(caller.status());
    return log;
  }
  absl::StatusOr<RobotAdmission::Ticket> ticket =
      admission_.Admit(caller->requester.robot_id, caller->limits);
  if (!ticket.ok()) {
    log->Finish(ticket.status());
    return log;
  }
  log->Admit(std::move(caller->requester), *std::move(ticket));
  return log;
}

grpc::ServerUnaryReactor* PerceptualMemoryService::Teach(
    grpc::CallbackServerContext* context, const v1::TeachRequest* request,
    v1::TeachResponse* response) {
  std::shared_ptr<CallLog> log = Begin(*context, ServerMetrics::kTeach);
  if (!log->admitted()) return log->reactor();
  if (absl::Status label = ValidateLabel(request->label()); !label.ok()) {
    return log->Finish(label);
  }
  DescribeInTurn(log->robot(), request->cloud(), context->deadline(),
                 [this, log, request,
                  response](absl::StatusOr<RecognitionCache::Entry> described) {
                   InsertView(log, request->label(), std::move(described),
                              LearningEvent::kTeach, response);
                 });
  return log->reactor();
}

absl::Status PerceptualMemoryService::AdmitMessage(
    const Caller& caller, RobotAdmission::Ticket& ticket) {
  absl::StatusOr<RobotAdmission::Ticket> admitted =
      admission_.Admit(caller.requester.robot_id, caller.limits);
  if (!admitted.ok()) return admitted.status();
  ticket = *std::move(admitted);
  return absl::OkStatus();
}

void PerceptualMemoryService::RecognizeInTurn(
    const std::string& robot, const v1::RecognizeRequest& request,
    v1::RecognizeResponse& response,
    std::chrono::system_clock::time_point deadline,
    std::function<void(const absl::Status&)> done) {
  InTurn(
      robot, deadline,
      [this, &robot, &request, &response, deadline, done] {
        RecognizeAsync(robot, request, response, deadline,
                       [this, done](const absl::Status& status) {
                         fair_.Done();
                         done(status);
                       });
      },
      done);
}

void PerceptualMemoryService::RecognizeAsync(
    const std::string& robot, const v1::RecognizeRequest& request,
    v1::RecognizeResponse& response,
    std::chrono::system_clock::time_point deadline,
    std::function<void(const absl::Status&)> done) {
  if (request.has_min_memory_version() &&
      request.min_memory_version() > pipeline_.version().applied()) {
    AfterVersion(deadline, request.min_memory_version(),
                 [this, &robot, &request, &response, deadline,
                  done = std::move(done)](absl::Status caught_up) {
                   if (!caught_up.ok()) {
                     done(caught_up);
                     return;
                   }
                   RecognizeAsync(robot, request, response, deadline, done);
                 });
    return;
  }
  const absl::StatusOr<int> checked = TopK(request);
  if (!checked.ok()) {
    done(checked.status());
    return;
  }
  const int top_k = *checked;
  using Clock = std::chrono::steady_clock;
  const Clock::time_point began = Clock::now();
  DescribeThen(
      request.cloud(),
      [this, &robot, top_k, &response, began, done = std::move(done)](
          absl::StatusOr<RecognitionCache::Entry> described) mutable {
        const Clock::time_point described_at = Clock::now();
        metrics_.RecordStage(
            ServerMetrics::kDescribe,
            std::chrono::duration<double>(described_at - began).count());
        if (!described.ok()) {
          done(described.status());
          return;
        }
        // The search runs here or on the batcher's thread; the entry lives
        // until it ends.
        auto entry =
            std::make_shared<RecognitionCache::Entry>(*std::move(described));
        // A sampled answer's search has enough neighbours to measure its
        // doubt for the review queue; the caller gets its top_k.
        const bool sampled = review_.Sample();
        batcher_.Recognize(
            entry->view, sampled ? std::max(top_k, kDoubtNeighbours) : top_k,
            [this, &robot, top_k, sampled, entry, &response, described_at,
             done = std::move(done)](absl::StatusOr<RecognitionResult> result) {
              const Clock::time_point found = Clock::now();
              metrics_.RecordStage(
                  ServerMetrics::kSearch,
                  std::chrono::duration<double>(found - described_at).count());
              if (!result.ok()) {
                done(result.status());
                return;
              }
              if (std::optional<AnswerDoubt> doubt =
                      sampled ? DoubtOf(*result) : std::nullopt;
                  doubt && review_.Wanted(doubt->usefulness)) {
                review_.Keep(ReviewCollector::EntryOf(robot, *result, *doubt,
                                                      entry->cloud));
              }
              if (result->neighbours.size() > static_cast<size_t>(top_k)) {
                result->neighbours.resize(static_cast<size_t>(top_k));
              }
              RecognitionToProto(*result, response);
              response.set_recognition_id(
                  cache_.Put(std::move(entry->cloud), std::move(entry->view)));
              metrics_.RecordStage(
                  ServerMetrics::kRespond,
                  std::chrono::duration<double>(Clock::now() - found).count());
              done(absl::OkStatus());
            });
      });
}

grpc::ServerUnaryReactor* PerceptualMemoryService::RecognizeScene(
    grpc::CallbackServerContext* context,
    const v1::RecognizeSceneRequest* request,
    v1::RecognizeSceneResponse* response) {
  std::shared_ptr<CallLog> log =
      Begin(*context, ServerMetrics::kRecognizeScene);
  if (!log->admitted()) return log->reactor();
  const absl::StatusOr<int> checked = TopK(*request);
  if (!checked.ok()) return log->Finish(checked.status());
  const int top_k = *checked;
  const auto deadline = context->deadline();
  AfterVersion(
      deadline, MinVersion(*request),
      [this, log, request, response, top_k, deadline](absl::Status caught_up) {
        if (!caught_up.ok()) {
          log->Finish(caught_up);
          return;
        }
        // In its robot's turn, on the describing executor.
        InTurn(
            log->robot(), deadline,
            [this, log, request, response, top_k] {
              describing_.Post([this, log, request, response, top_k] {
                scenes_.Recognize(*request, top_k, *response,
                                  [this, log](const absl::Status& status,
                                              std::vector<AnsweredObject>) {
                                    fair_.Done();
                                    log->Finish(status);
                                  });
              });
            },
            [log](const absl::Status& expired) { log->Finish(expired); });
      });
  return log->reactor();
}

absl::StatusOr<RecognitionCache::Entry>
PerceptualMemoryService::DescribeRequestCloud(
    const v1::PointCloud& proto) const {
  absl::StatusOr<PointCloud> cloud = CloudFromProto(proto, limits_.max_points);
  if (!cloud.ok()) return cloud.status();
  absl::StatusOr<PointCloud> prepared = PrepareCloud(*std::move(cloud));
  if (!prepared.ok()) return prepared.status();
  absl::StatusOr<ObjectView> view =
      DescribePreparedCloud(*prepared, memory_.options());
  if (!view.ok()) return view.status();
  return RecognitionCache::Entry{*std::move(prepared), *std::move(view)};
}

grpc::ServerUnaryReactor* PerceptualMemoryService::Recognize(
    grpc::CallbackServerContext* context, const v1::RecognizeRequest* request,
    v1::RecognizeResponse* response) {
  std::shared_ptr<CallLog> log = Begin(*context, ServerMetrics::kRecognize);
  if (!log->admitted()) return log->reactor();
  const auto deadline = context->deadline();
  // Caught up first, so that no slot waits on the log.
  AfterVersion(deadline, MinVersion(*request),
               [this, log, request, response, deadline](absl::Status caught) {
                 if (!caught.ok()) {
                   log->Finish(caught);
                   return;
                 }
                 RecognizeInTurn(log->robot(), *request, *response, deadline,
                                 [log](const absl::Status& status) {
                                   log->Finish(status);
                                 });
               });
  return log->reactor();
}

grpc::ServerUnaryReactor* PerceptualMemoryService::Correct(
    grpc::CallbackServerContext* context, const v1::CorrectRequest* request,
    v1::CorrectResponse* response) {
  std::shared_ptr<CallLog> log = Begin(*context, ServerMetrics::kCorrect);
  if (!log->admitted()) return log->reactor();
  if (absl::Status label = ValidateLabel(request->label()); !label.ok()) {
    return log->Finish(label);
  }
  switch (request->view_case()) {
    case v1::CorrectRequest::kRecognitionId: {
      const std::string origin(
          RecognitionCache::ReplicaOf(request->recognition_id()));
      if (!origin.empty() && origin != cache_.replica_id() &&
          context->client_metadata().count(
              CorrectForwarder::kForwardedHeader) == 0) {
        // Another replica holds the view (see CorrectForwarder).
        blocking_.Post([this, log, origin, context, request, response] {
          forwarder_.Forward(
              origin, *request, context->client_metadata(), context->deadline(),
              response, [log](absl::Status status) { log->Finish(status); });
        });
        return log->reactor();
      }
      std::optional<RecognitionCache::Entry> entry =
          cache_.Get(request->recognition_id());
      metrics_.RecordCorrectById(entry.has_value());
      if (!entry) {
        return log->Finish(absl::NotFoundError(absl::StrCat(
            "recognition_id '", request->recognition_id().substr(0, 64),
            "' is unknown or expired; send the cloud instead")));
      }
      InsertView(log, request->label(), *std::move(entry),
                 LearningEvent::kCorrect, response);
      return log->reactor();
    }
    case v1::CorrectRequest::kCloud:
      DescribeInTurn(log->robot(), request->cloud(), context->deadline(),
                     [this, log, request, response](
                         absl::StatusOr<RecognitionCache::Entry> described) {
                       InsertView(log, request->label(), std::move(described),
                                  LearningEvent::kCorrect, response);
                     });
      return log->reactor();
    case v1::CorrectRequest::kTrack:
      CorrectTrack(log, *request, *response);
      return log->reactor();
    case v1::CorrectRequest::VIEW_NOT_SET:
      break;
  }
  return log->Finish(absl::InvalidArgumentError(
      "none of recognition_id, cloud and track is set; Correct needs one"));
}

grpc::ServerBidiReactor<v1::RecognizeRequest, v1::RecognizeStreamResponse>*
PerceptualMemoryService::RecognizeStream(grpc::CallbackServerContext* context) {
  absl::StatusOr<Caller> robot =
      Admit(*context, ServerMetrics::kRecognizeStream);
  if (!robot.ok()) {
    spdlog::warn("rpc=RecognizeStream code={} message=\"{}\"",
                 absl::StatusCodeToString(robot.status().code()),
                 std::string(robot.status().message()));
    return new RefusedStream<v1::RecognizeRequest, v1::RecognizeStreamResponse>(
        robot.status());
  }
  return new RecognizeStreamReactor(*this, *std::move(robot));
}

grpc::ServerUnaryReactor* PerceptualMemoryService::TrackFrame(
    grpc::CallbackServerContext* context, const v1::TrackFrameRequest* request,
    v1::TrackFrameResponse* response) {
  std::shared_ptr<CallLog> log = Begin(*context, ServerMetrics::kTrackFrame);
  if (!log->admitted()) return log->reactor();
  TrackAsync(log->robot(), *request, nullptr, *response, context->deadline(),
             [log](const absl::Status& status) { log->Finish(status); });
  return log->reactor();
}

grpc::ServerBidiReactor<v1::TrackFrameRequest, v1::TrackFrameResponse>*
PerceptualMemoryService::TrackScenes(grpc::CallbackServerContext* context) {
  absl::StatusOr<Caller> robot = Admit(*context, ServerMetrics::kTrackScenes);
  if (!robot.ok()) {
    spdlog::warn("rpc=TrackScenes code={} message=\"{}\"",
                 absl::StatusCodeToString(robot.status().code()),
                 std::string(robot.status().message()));
    return new RefusedStream<v1::TrackFrameRequest, v1::TrackFrameResponse>(
        robot.status());
  }
  return new TrackScenesReactor(*this, *std::move(robot));
}

void PerceptualMemoryService::TrackAsync(
    const std::string& robot, const v1::TrackFrameRequest& request,
    const void* stream, v1::TrackFrameResponse& response,
    std::chrono::system_clock::time_point deadline,
    std::function<void(const absl::Status&)> done) {
  const absl::StatusOr<int> top_k = TopK(request.scene());
  if (!top_k.ok()) {
    done(top_k.status());
    return;
  }
  AfterVersion(
      deadline, MinVersion(request.scene()),
      [this, robot, &request, stream, &response, top_k = *top_k, deadline,
       done = std::move(done)](absl::Status caught_up) {
        if (!caught_up.ok()) {
          done(caught_up);
          return;
        }
        // In its robot's turn, on the describing executor.
        InTurn(
            robot, deadline,
            [this, robot, &request, stream, &response, top_k, done] {
              describing_.Post(
                  [this, robot, &request, stream, &response, top_k, done] {
                    sessions_.Track(robot, request, top_k, stream, response,
                                    [this, done](const absl::Status& status) {
                                      fair_.Done();
                                      done(status);
                                    });
                  });
            },
            done);
      });
}

grpc::ServerUnaryReactor* PerceptualMemoryService::ListSessions(
    grpc::CallbackServerContext* context,
    const v1::ListSessionsRequest* request,
    v1::ListSessionsResponse* response) {
  std::shared_ptr<CallLog> log = Begin(*context, ServerMetrics::kListSessions);
  if (!log->admitted()) return log->reactor();
  if (!request->robot_id().empty()) {
    if (absl::Status valid = ValidateRobotId("robot_id", request->robot_id());
        !valid.ok()) {
      return log->Finish(valid);
    }
  }
  for (v1::SessionInfo& info : sessions_.List(request->robot_id())) {
    *response->add_sessions() = std::move(info);
  }
  response->set_replica_id(cache_.replica_id());
  return log->Finish(absl::OkStatus());
}

grpc::ServerUnaryReactor* PerceptualMemoryService::GetSession(
    grpc::CallbackServerContext* context, const v1::GetSessionRequest* request,
    v1::GetSessionResponse* response) {
  std::shared_ptr<CallLog> log = Begin(*context, ServerMetrics::kGetSession);
  if (!log->admitted()) return log->reactor();
  absl::StatusOr<std::string> robot =
      RobotOrCaller("robot_id", request->robot_id(), log->robot());
  if (!robot.ok()) return log->Finish(robot.status());
  absl::StatusOr<v1::GetSessionResponse> got = sessions_.Get(
      *robot, request->session(), request->include_cloud(),
      request->has_after_frame() ? std::optional(request->after_frame())
                                 : std::nullopt);
  if (!got.ok()) return log->Finish(got.status());
  *response = *std::move(got);
  return log->Finish(absl::OkStatus());
}

grpc::ServerUnaryReactor* PerceptualMemoryService::FindObjects(
    grpc::CallbackServerContext* context, const v1::FindObjectsRequest* request,
    v1::FindObjectsResponse* response) {
  std::shared_ptr<CallLog> log = Begin(*context, ServerMetrics::kFindObjects);
  if (!log->admitted()) return log->reactor();
  absl::StatusOr<storage::SightingQuery> query =
      SightingQueryFromProto(*request);
  if (!query.ok()) return log->Finish(query.status());
  // The store is read (after this replica's pending sightings are
  // written): off gRPC's callback thread.
  blocking_.Post([this, log, query = *std::move(query), response] {
    absl::StatusOr<std::vector<storage::Sighting>> found =
        sightings_.Find(query);
    if (!found.ok()) {
      log->Finish(found.status());
      return;
    }
    for (const storage::Sighting& sighting : *found) {
      SightingToProto(sighting, *response->add_sightings());
    }
    log->Finish(absl::OkStatus());
  });
  return log->reactor();
}

grpc::ServerUnaryReactor* PerceptualMemoryService::ListCategories(
    grpc::CallbackServerContext* context,
    const v1::ListCategoriesRequest* request,
    v1::ListCategoriesResponse* response) {
  std::shared_ptr<CallLog> log =
      Begin(*context, ServerMetrics::kListCategories);
  if (!log->admitted()) return log->reactor();
  AfterVersion(context->deadline(), MinVersion(*request),
               [this, log, response](absl::Status ok) {
                 if (ok.ok())
                   CategoriesToProto(memory_.Categories(), *response);
                 log->Finish(ok);
               });
  return log->reactor();
}

grpc::ServerUnaryReactor* PerceptualMemoryService::ListInstances(
    grpc::CallbackServerContext* context,
    const v1::ListInstancesRequest* request,
    v1::ListInstancesResponse* response) {
  std::shared_ptr<CallLog> log = Begin(*context, ServerMetrics::kListInstances);
  if (!log->admitted()) return log->reactor();
  if (request->page_size() < 0 || request->page_size() > kMaxPageSize) {
    return log->Finish(absl::InvalidArgumentError(absl::StrCat(
        "page_size is ", request->page_size(), "; it must be in [0, ",
        kMaxPageSize, "] (0 means ", kDefaultPageSize, ")")));
  }
  const int page_size =
      request->page_size() == 0 ? kDefaultPageSize : request->page_size();
  InstanceId after = 0;
  if (!request->page_token().empty() &&
      (!absl::SimpleAtoi(request->page_token(), &after) || after < 0)) {
    return log->Finish(absl::InvalidArgumentError(
        "page_token is malformed; pass next_page_token unchanged"));
  }
  AfterVersion(context->deadline(), MinVersion(*request),
               [=, this](absl::Status caught_up) {
                 if (!caught_up.ok()) {
                   log->Finish(caught_up);
                   return;
                 }
                 ListInstancesFromStore(log, *request, *response, page_size,
                                        after);
               });
  return log->reactor();
}

void PerceptualMemoryService::ListInstancesFromStore(
    std::shared_ptr<CallLog> log, const v1::ListInstancesRequest& request,
    v1::ListInstancesResponse& response, int page_size, InstanceId after) {
  // Database reads wait on the disk or network: off gRPC's callback thread.
  blocking_.Post([this, log, &request, &response, page_size, after] {
    absl::StatusOr<std::vector<storage::InstanceRecord>> records = store_.List(
        {request.category(), request.robot_id(), 0}, after, page_size + 1);
    if (!records.ok()) {
      log->Finish(records.status());
      return;
    }
    const bool more = records->size() > static_cast<size_t>(page_size);
    if (more) records->pop_back();
    for (const storage::InstanceRecord& record : *records) {
      InstanceRecordToProto(record, *response.add_instances());
    }
    if (more) response.set_next_page_token(absl::StrCat(records->back().id));
    log->Finish(absl::OkStatus());
  });
}

grpc::ServerUnaryReactor* PerceptualMemoryService::GetInstance(
    grpc::CallbackServerContext* context, const v1::GetInstanceRequest* request,
    v1::Instance* response) {
  std::shared_ptr<CallLog> log = Begin(*context, ServerMetrics::kGetInstance);
  if (!log->admitted()) return log->reactor();
  AfterVersion(
      context->deadline(), MinVersion(*request),
      [this, log, request, response](absl::Status caught_up) {
        if (!caught_up.ok()) {
          log->Finish(caught_up);
          return;
        }
        absl::StatusOr<Instance> instance =
            memory_.GetInstance(request->instance_id());
        if (!instance.ok()) {
          log->Finish(instance.status());
          return;
        }
        InstanceToProto(*instance, *response);
        // The point count and the view are read from the database:
        // off gRPC's callback thread.
        blocking_.Post([this, log, id = instance->id, request, response] {
          log->Finish(AddStoredView(id, request->include_cloud(), *response));
        });
      });
  return log->reactor();
}

absl::Status PerceptualMemoryService::AddStoredView(InstanceId id,
                                                    bool include_cloud,
                                                    v1::Instance& response) {
  // The listing's row: the point count, and where a track's view was seen
  // (the memory keeps neither).
  absl::StatusOr<storage::InstanceRecord> record = store_.Record(id);
  if (!record.ok()) return record.status();
  InstanceRecordToProto(*record, response);
  if (include_cloud) {
    absl::StatusOr<PointCloud> cloud = store_.Cloud(id);
    if (!cloud.ok()) return cloud.status();
    *response.mutable_cloud() = CloudToProto(*cloud);
  }
  return absl::OkStatus();
}

grpc::ServerUnaryReactor* PerceptualMemoryService::DeleteInstance(
    grpc::CallbackServerContext* context,
    const v1::DeleteInstanceRequest* request,
    v1::DeleteInstanceResponse* response) {
  std::shared_ptr<CallLog> log =
      Begin(*context, ServerMetrics::kDeleteInstance);
  if (!log->admitted()) return log->reactor();
  pipeline_.Delete(request->instance_id(), log->requester(),
                   [log, response](absl::StatusOr<WritePipeline::Removed> r) {
                     if (r.ok()) response->set_memory_version(r->version);
                     log->Finish(r.status());
                   });
  return log->reactor();
}

grpc::ServerUnaryReactor* PerceptualMemoryService::ForgetCategory(
    grpc::CallbackServerContext* context,
    const v1::ForgetCategoryRequest* request,
    v1::ForgetCategoryResponse* response) {
  std::shared_ptr<CallLog> log =
      Begin(*context, ServerMetrics::kForgetCategory);
  if (!log->admitted()) return log->reactor();
  if (absl::Status label = ValidateLabel(request->name()); !label.ok()) {
    return log->Finish(label);
  }
  pipeline_.Forget(
      request->name(), log->requester(),
      [log, response](absl::StatusOr<WritePipeline::Removed> removed) {
        if (removed.ok()) {
          response->set_deleted_count(static_cast<int64_t>(removed->count));
          response->set_memory_version(removed->version);
        }
        log->Finish(removed.status());
      });
  return log->reactor();
}

grpc::ServerUnaryReactor* PerceptualMemoryService::GetMemoryInfo(
    grpc::CallbackServerContext* context, const v1::GetMemoryInfoRequest*,
    v1::GetMemoryInfoResponse* response) {
  std::shared_ptr<CallLog> log = Begin(*context, ServerMetrics::kGetMemoryInfo);
  if (!log->admitted()) return log->reactor();
  const RecognitionOptions& options = memory_.options();
  *response->mutable_config() = ConfigToProto(options);
  response->set_instance_count(static_cast<int64_t>(memory_.size()));
  response->set_category_count(
      static_cast<int64_t>(memory_.Categories().size()));
  response->set_server_version(BuildDescription());
  response->set_max_points(limits_.max_points);
  response->set_max_message_bytes(limits_.max_message_bytes);
  response->set_max_scene_points(limits_.max_scene_points);
  *response->mutable_scene_defaults() = SceneOptionsToProto(limits_.scene);
  response->set_recognition_cache_size(static_cast<int32_t>(cache_.capacity()));
  response->set_recognition_cache_ttl_seconds(
      static_cast<int32_t>(cache_.time_to_live().count()));
  response->set_descriptor_size(ShapeDescriptorSize(options.shape));
  response->set_memory_version(pipeline_.version().applied());
  response->set_log_head(pipeline_.version().known_head());
  response->set_replica_id(cache_.replica_id());
  response->set_storage(store_.location());
  absl::StatusOr<AuthState> auth = authenticator_.State();
  if (!auth.ok()) return log->Finish(auth.status());
  response->set_auth(std::string(AuthStateName(*auth)));
  response->set_token_count(static_cast<int64_t>(auth->token_count));
  return log->Finish(absl::OkStatus());
}

grpc::ServerUnaryReactor* PerceptualMemoryService::Backup(
    grpc::CallbackServerContext* context, const v1::BackupRequest* request,
    v1::BackupResponse* response) {
  std::shared_ptr<CallLog> log = Begin(*context, ServerMetrics::kBackup);
  if (!log->admitted()) return log->reactor();
  // A backup copies the whole file: off gRPC's callback thread, beside the
  // writer.
  blocking_.Post([this, log, request, response] {
    absl::StatusOr<storage::MemoryStore::BackupSummary> backup =
        store_.Backup(request->destination());
    if (!backup.ok()) {
      log->Finish(backup.status());
      return;
    }
    response->set_instance_count(backup->instance_count);
    response->set_bytes(backup->bytes);
    spdlog::info("backup to {}: {} instances, {} bytes", request->destination(),
                 backup->instance_count, backup->bytes);
    log->Finish(absl::OkStatus());
  });
  return log->reactor();
}

grpc::ServerUnaryReactor* PerceptualMemoryService::AddToken(
    grpc::CallbackServerContext* context, const v1::AddTokenRequest* request,
    v1::AddTokenResponse* response) {
  std::shared_ptr<CallLog> log = Begin(*context, ServerMetrics::kAddToken);
  if (!log->admitted()) return log->reactor();
  absl::StatusOr<Role> role = ParseRole(request->role());
  if (!role.ok()) return log->Finish(role.status());
  constexpr int64_t kMaxExpirySeconds = 10LL * 366 * 24 * 3600;
  if (request->expires_in_seconds() < 0 ||
      request->expires_in_seconds() > kMaxExpirySeconds) {
    return log->Finish(absl::InvalidArgumentError(absl::StrCat(
        "expires_in_seconds must be 0 (never) to ", kMaxExpirySeconds,
        " (ten years); got ", request->expires_in_seconds())));
  }
  const int64_t expires =
      request->expires_in_seconds() == 0
          ? 0
          : UnixMicros() + request->expires_in_seconds() * 1'000'000;
  storage::CallLimits limits;
  if (request->has_max_calls_in_flight()) {
    limits.max_calls_in_flight = request->max_calls_in_flight();
  }
  if (request->has_max_calls_per_second()) {
    limits.max_calls_per_second = request->max_calls_per_second();
  }
  if (absl::Status valid = ValidateCallLimits(limits); !valid.ok()) {
    return log->Finish(valid);
  }
  blocking_.Post([this, log, request, response, role = *role, expires, limits] {
    absl::StatusOr<storage::NewToken> made = tokens_->Add(
        request->robot_id(), RoleName(role), expires, limits, log->requester());
    if (!made.ok()) {
      log->Finish(made.status());
      return;
    }
    response->set_token(made->secret);
    TokenToProto(made->record, *response->mutable_info());
    spdlog::info("token {} added for robot {} ({}) by {}",
                 made->record.sha256_prefix, made->record.robot_id,
                 made->record.role, log->robot());
    log->Finish(absl::OkStatus());
  });
  return log->reactor();
}

grpc::ServerUnaryReactor* PerceptualMemoryService::RevokeToken(
    grpc::CallbackServerContext* context, const v1::RevokeTokenRequest* request,
    v1::RevokeTokenResponse* response) {
  std::shared_ptr<CallLog> log = Begin(*context, ServerMetrics::kRevokeToken);
  if (!log->admitted()) return log->reactor();
  blocking_.Post([this, log, request, response] {
    absl::StatusOr<int64_t> revoked =
        tokens_->Revoke(request->robot_id(), log->requester());
    if (!revoked.ok()) {
      log->Finish(revoked.status());
      return;
    }
    response->set_revoked_count(*revoked);
    spdlog::info("{} token(s) of robot {} revoked by {}", *revoked,
                 request->robot_id(), log->robot());
    log->Finish(absl::OkStatus());
  });
  return log->reactor();
}

grpc::ServerUnaryReactor* PerceptualMemoryService::ListTokens(
    grpc::CallbackServerContext* context, const v1::ListTokensRequest*,
    v1::ListTokensResponse* response) {
  std::shared_ptr<CallLog> log = Begin(*context, ServerMetrics::kListTokens);
  if (!log->admitted()) return log->reactor();
  blocking_.Post([this, log, response] {
    absl::StatusOr<std::vector<storage::TokenRecord>> records = tokens_->List();
    if (!records.ok()) {
      log->Finish(records.status());
      return;
    }
    for (const storage::TokenRecord& record : *records) {
      TokenToProto(record, *response->add_tokens());
    }
    log->Finish(absl::OkStatus());
  });
  return log->reactor();
}

grpc::ServerUnaryReactor* PerceptualMemoryService::ListAudit(
    grpc::CallbackServerContext* context, const v1::ListAuditRequest* request,
    v1::ListAuditResponse* response) {
  std::shared_ptr<CallLog> log = Begin(*context, ServerMetrics::kListAudit);
  if (!log->admitted()) return log->reactor();
  blocking_.Post([this, log, request, response] {
    absl::StatusOr<std::vector<storage::AuditRecord>> records =
        audit_.Find(AuditQueryFromProto(*request));
    if (!records.ok()) {
      log->Finish(records.status());
      return;
    }
    for (const storage::AuditRecord& record : *records) {
      AuditToProto(record, *response->add_entries());
    }
    log->Finish(absl::OkStatus());
  });
  return log->reactor();
}

grpc::ServerUnaryReactor* PerceptualMemoryService::ListReview(
    grpc::CallbackServerContext* context, const v1::ListReviewRequest* request,
    v1::ListReviewResponse* response) {
  std::shared_ptr<CallLog> log = Begin(*context, ServerMetrics::kListReview);
  if (!log->admitted()) return log->reactor();
  blocking_.Post([this, log, request, response] {
    absl::StatusOr<std::vector<storage::ReviewEntry>> entries =
        review_queue_.List(ReviewQueryFromProto(*request));
    if (!entries.ok()) {
      log->Finish(entries.status());
      return;
    }
    for (const storage::ReviewEntry& entry : *entries) {
      ReviewToProto(entry, *response->add_entries());
    }
    log->Finish(absl::OkStatus());
  });
  return log->reactor();
}

grpc::ServerUnaryReactor* PerceptualMemoryService::GetReviewEntry(
    grpc::CallbackServerContext* context,
    const v1::GetReviewEntryRequest* request, v1::ReviewEntry* response) {
  std::shared_ptr<CallLog> log =
      Begin(*context, ServerMetrics::kGetReviewEntry);
  if (!log->admitted()) return log->reactor();
  blocking_.Post([this, log, request, response] {
    absl::StatusOr<storage::ReviewEntry> entry =
        review_queue_.Get(request->entry_id());
    if (entry.ok()) ReviewToProto(*entry, *response);
    log->Finish(entry.status());
  });
  return log->reactor();
}

grpc::ServerUnaryReactor* PerceptualMemoryService::AnswerReview(
    grpc::CallbackServerContext* context,
    const v1::AnswerReviewRequest* request,
    v1::AnswerReviewResponse* response) {
  std::shared_ptr<CallLog> log = Begin(*context, ServerMetrics::kAnswerReview);
  if (!log->admitted()) return log->reactor();
  absl::StatusOr<storage::ReviewAction> action =
      ReviewActionFromProto(request->action());
  if (!action.ok()) return log->Finish(action.status());
  if (*action == storage::ReviewAction::kCorrect) {
    if (absl::Status label = ValidateLabel(request->label()); !label.ok()) {
      return log->Finish(label);
    }
  } else if (!request->label().empty()) {
    return log->Finish(absl::InvalidArgumentError(
        "label is set, but only REVIEW_ACTION_CORRECT takes one"));
  }
  blocking_.Post([this, log, request, response, action = *action] {
    absl::StatusOr<storage::ReviewEntry> entry =
        review_queue_.Get(request->entry_id());
    if (!entry.ok()) {
      log->Finish(entry.status());
      return;
    }
    if (entry->action != storage::ReviewAction::kPending) {
      log->Finish(storage::ReviewQueue::AnsweredAlready(*entry));
      return;
    }
    storage::ReviewAnswer answer{entry->id, action, "", log->requester(),
                                 UnixMicros()};
    if (action == storage::ReviewAction::kSkip) {
      log->Finish(review_queue_.Skip(answer));
      return;
    }
    if (action == storage::ReviewAction::kConfirm && entry->label.empty()) {
      log->Finish(absl::InvalidArgumentError(absl::StrCat(
          "review entry ", entry->id,
          " was answered \"unknown\": there is no category to confirm; "
          "correct it to one")));
      return;
    }
    answer.label = action == storage::ReviewAction::kConfirm ? entry->label
                                                             : request->label();
    absl::StatusOr<ObjectView> view =
        DescribePreparedCloud(entry->cloud, memory_.options());
    if (!view.ok()) {
      log->Finish(view.status());
      return;
    }
    const std::string label = answer.label;
    pipeline_.Insert(
        label, *std::move(view), std::move(entry->cloud),
        Provenance{log->robot(), answer.unix_micros, LearningEvent::kCorrect},
        log->requester(),
        [this, log, response,
         id = entry->id](absl::StatusOr<WritePipeline::Written> written) {
          if (written.ok()) {
            response->set_instance_id(written->id);
            response->set_memory_version(written->version);
            log->Finish(absl::OkStatus());
            return;
          }
          if (!absl::IsFailedPrecondition(written.status())) {
            log->Finish(written.status());
            return;
          }
          // Another reviewer's answer came first: say whose (off the
          // writer's thread, which must not block).
          blocking_.Post([this, log, id, lost = written.status()] {
            absl::StatusOr<storage::ReviewEntry> now = review_queue_.Get(id);
            log->Finish(now.ok() &&
                                now->action != storage::ReviewAction::kPending
                            ? storage::ReviewQueue::AnsweredAlready(*now)
                            : lost);
          });
        },
        answer);
  });
  return log->reactor();
}

}  // namespace objmem::server
