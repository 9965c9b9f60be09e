#include "server/tracking_sessions.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <utility>

#include "absl/strings/str_cat.h"
#include "objmem/cloud_proto.h"
#include "objmem/tracking_options_proto.h"
#include "server/proto_conversion.h"

namespace objmem::server {
namespace {

// A frame's finite points, every k-th for at most kWatchedPoints: what a
// watcher draws. Nullopt for a cloud the scene could not read either.
std::optional<v1::PointCloud> WatchedPoints(const v1::PointCloud& frame) {
  absl::StatusOr<PointCloud> cloud =
      CloudFromProto(frame, std::numeric_limits<int>::max());
  if (!cloud.ok()) return std::nullopt;
  const size_t n = cloud->size();
  const size_t stride =
      std::max<size_t>(1, (n + TrackingSessions::kWatchedPoints - 1) /
                              TrackingSessions::kWatchedPoints);
  PointCloud kept;
  kept.xyz.reserve(3 * (n / stride + 1));
  if (cloud->has_color()) kept.rgb.reserve(3 * (n / stride + 1));
  for (size_t p = 0; p < n; p += stride) {
    const float* xyz = &cloud->xyz[3 * p];
    if (!std::isfinite(xyz[0]) || !std::isfinite(xyz[1]) ||
        !std::isfinite(xyz[2])) {
      continue;
    }
    kept.xyz.insert(kept.xyz.end(), xyz, xyz + 3);
    if (cloud->has_color()) {
      kept.rgb.insert(kept.rgb.end(), &cloud->rgb[3 * p],
                      &cloud->rgb[3 * p] + 3);
    }
  }
  return CloudToProto(kept);
}

absl::Status ValidateSessionName(const std::string& name) {
  if (name.empty() || name.size() > kMaxSessionNameBytes) {
    return absl::InvalidArgumentError(absl::StrCat("session is ", name.size(),
                                                   " bytes; it must be 1 to ",
                                                   kMaxSessionNameBytes));
  }
  for (char c : name) {
    const bool allowed = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') ||
                         (c >= '0' && c <= '9') || c == '.' || c == '_' ||
                         c == '-';
    if (!allowed) {
      return absl::InvalidArgumentError(
          "session may hold only letters, digits, '.', '_' and '-'");
    }
  }
  return absl::OkStatus();
}

// The frame's size as the session compares it: the packed layout's, else
// the ROS layout's own.
std::pair<uint32_t, uint32_t> FrameSize(
    const v1::RecognizeSceneRequest& scene) {
  if (scene.cloud().has_ros()) {
    return {scene.cloud().ros().width(), scene.cloud().ros().height()};
  }
  return {scene.width(), scene.height()};
}

// A frame's confirmed tracks with a fused label, as sightings.
std::vector<storage::Sighting> Sightings(
    const std::string& robot, const std::string& session,
    int64_t opened_unix_micros, const std::string& frame,
    const std::vector<TrackSummary>& tracks) {
  std::vector<storage::Sighting> sightings;
  for (const TrackSummary& track : tracks) {
    if (track.state != TrackState::kConfirmed || track.fused_label.empty()) {
      continue;
    }
    storage::Sighting& sighting = sightings.emplace_back();
    sighting.robot_id = robot;
    sighting.session = session;
    sighting.session_opened_unix_micros = opened_unix_micros;
    sighting.track_id = track.track_id;
    sighting.label = track.fused_label;
    sighting.confidence = track.confidence;
    sighting.frame = frame;
    const SceneObjectGeometry& box = track.geometry;
    std::copy(box.centroid.begin(), box.centroid.end(),
              sighting.position.begin());
    std::copy(box.min.begin(), box.min.end(), sighting.box_min.begin());
    std::copy(box.max.begin(), box.max.end(), sighting.box_max.begin());
    std::copy(box.box_center.begin(), box.box_center.end(),
              sighting.box_center.begin());
    std::copy(box.box_orientation.begin(), box.box_orientation.end(),
              sighting.box_orientation.begin());
    std::copy(box.box_extents.begin(), box.box_extents.end(),
              sighting.box_extents.begin());
    sighting.first_stamp = track.first_stamp;
    sighting.last_stamp = track.last_stamp;
  }
  return sightings;
}

}  // namespace

TrackingSessions::TrackingSessions(SceneRecognizer& scenes,
                                   SightingRecorder& sightings,
                                   const RecognitionOptions& recognition,
                                   SessionLimits limits,
                                   const TrackerOptions& defaults,
                                   OnDoubtfulTrack doubtful,
                                   std::function<Clock::time_point()> now)
    : scenes_(scenes),
      sightings_(sightings),
      recognition_(recognition),
      limits_(limits),
      defaults_(defaults),
      doubtful_(std::move(doubtful)),
      now_(std::move(now)) {}

void TrackingSessions::ExpireLocked(Clock::time_point now) {
  for (auto it = sessions_.begin(); it != sessions_.end();) {
    // Held past the erase, so that the session (and its mutex) outlives
    // the lock on it.
    const std::shared_ptr<Session> session = it->second;
    bool idle = false;
    {
      std::lock_guard<std::mutex> lock(session->mutex);
      idle = session->stream == nullptr &&
             now - session->last_used > limits_.idle_timeout;
    }
    it = idle ? sessions_.erase(it) : std::next(it);
  }
}

absl::StatusOr<std::pair<std::shared_ptr<TrackingSessions::Session>, bool>>
TrackingSessions::Attach(const std::string& robot,
                         const v1::TrackFrameRequest& request,
                         const void* stream) {
  if (absl::Status valid = ValidateSessionName(request.session());
      !valid.ok()) {
    return valid;
  }
  const TrackerOptions options =
      TrackerOptionsFromProto(request.options(), defaults_);
  if (absl::Status valid = ValidateTrackerOptions(options); !valid.ok()) {
    return valid;
  }
  if (request.has_camera_pose()) {
    if (absl::Status valid = ValidateCameraPose(
            CameraPoseFromProto(request.camera_pose()), "camera_pose");
        !valid.ok()) {
      return valid;
    }
  }
  const auto [width, height] = FrameSize(request.scene());
  const Clock::time_point now = now_();
  std::lock_guard<std::mutex> lock(mutex_);
  ExpireLocked(now);
  const Key key{robot, request.session()};
  auto found = sessions_.find(key);
  if (found == sessions_.end()) {
    if (sessions_.size() >= static_cast<size_t>(limits_.max_sessions)) {
      return absl::ResourceExhaustedError(absl::StrCat(
          "this replica has ", sessions_.size(),
          " tracking sessions open, --max-sessions ", limits_.max_sessions,
          "; end one (or wait for an idle one to expire)"));
    }
    auto session = std::make_shared<Session>(options, recognition_);
    session->stream = stream;
    session->posed = request.has_camera_pose();
    session->width = width;
    session->height = height;
    session->frame_id = request.frame_id();
    session->fixed_frame = request.fixed_frame();
    session->last_used = now;
    session->opened_unix_micros = UnixMicros();
    sessions_.emplace(key, session);
    return std::make_pair(std::move(session), true);
  }
  std::shared_ptr<Session> session = found->second;
  std::lock_guard<std::mutex> session_lock(session->mutex);
  const std::string& name = request.session();
  if (session->stream != stream) {
    return absl::AlreadyExistsError(absl::StrCat(
        "session ", name,
        session->stream != nullptr ? " is open on another TrackScenes stream"
                                   : " is open for TrackFrame calls"));
  }
  if (request.has_options() && options != session->options) {
    return absl::FailedPreconditionError(absl::StrCat(
        "options differ from session ", name,
        "'s, which its first frame set; open another session to change them"));
  }
  if (request.has_camera_pose() != session->posed) {
    return absl::InvalidArgumentError(absl::StrCat(
        "camera_pose is ", request.has_camera_pose() ? "set" : "unset",
        " but session ", name, "'s frames are ",
        session->posed ? "posed" : "from a fixed camera",
        "; every frame of a session has a pose or none does"));
  }
  if (width != session->width || height != session->height) {
    return absl::InvalidArgumentError(absl::StrCat(
        "the frame is ", width, " x ", height, " but session ", name,
        "'s frames are ", session->width, " x ", session->height));
  }
  if (!request.frame_id().empty() && request.frame_id() != session->frame_id) {
    return absl::InvalidArgumentError(
        absl::StrCat("frame_id is '", request.frame_id(), "' but session ",
                     name, "'s camera is '", session->frame_id, "'"));
  }
  session->last_used = now;
  return std::make_pair(std::move(session), false);
}

void TrackingSessions::Track(const std::string& robot,
                             const v1::TrackFrameRequest& request, int top_k,
                             const void* stream,
                             v1::TrackFrameResponse& response, Done done) {
  absl::StatusOr<std::pair<std::shared_ptr<Session>, bool>> attached =
      Attach(robot, request, stream);
  if (!attached.ok()) {
    done(attached.status());
    return;
  }
  // (Named apart: clang 14 cannot capture structured bindings.)
  std::shared_ptr<Session> session = std::move(attached->first);
  const bool opened = attached->second;
  // A frame that fails leaves no session it opened behind.
  auto refuse = [this, robot, &request, session, opened,
                 done](const absl::Status& status) {
    if (opened) {
      std::lock_guard<std::mutex> lock(mutex_);
      auto it = sessions_.find({robot, request.session()});
      if (it != sessions_.end() && it->second == session) {
        std::lock_guard<std::mutex> session_lock(session->mutex);
        if (session->frames == 0) sessions_.erase(it);
      }
    }
    done(status);
  };
  const int searched = std::max(top_k, session->options.fusion_neighbours);
  scenes_.Recognize(
      request.scene(), searched, *response.mutable_scene(),
      [this, robot, &request, &response, session, opened, top_k, refuse, done](
          const absl::Status& status, std::vector<AnsweredObject> answered) {
        if (!status.ok()) {
          refuse(status);
          return;
        }
        std::vector<TrackedView> views;
        views.reserve(answered.size());
        std::vector<std::string> recognition_ids;
        if (doubtful_) {
          for (const AnsweredObject& answer : answered) {
            recognition_ids.push_back(answer.recognition_id);
          }
        }
        for (AnsweredObject& answer : answered) {
          views.push_back({answer.geometry, std::move(answer.view),
                           std::move(answer.recognition),
                           std::move(answer.recognition_id)});
        }
        std::optional<CameraPose> pose;
        if (request.has_camera_pose()) {
          pose = CameraPoseFromProto(request.camera_pose());
        }
        std::unique_lock<std::mutex> lock(session->mutex);
        absl::StatusOr<TrackedFrame> tracked =
            session->tracker.Update(request.stamp(), pose, std::move(views));
        if (!tracked.ok()) {
          lock.unlock();
          refuse(tracked.status());
          return;
        }
        response.set_session(request.session());
        response.set_session_opened(opened);
        response.set_frame(session->frames++);
        response.set_frame_id(session->posed ? session->fixed_frame
                                             : session->frame_id);
        session->last_used = now_();
        lock.unlock();
        sightings_.Note(Sightings(robot, request.session(),
                                  session->opened_unix_micros,
                                  response.frame_id(), tracked->objects));
        if (doubtful_) {
          NoteDoubtful(robot, request.session(), session->opened_unix_micros,
                       tracked->objects, recognition_ids, response.scene());
        }
        v1::RecognizeSceneResponse& scene = *response.mutable_scene();
        for (size_t i = 0; i < tracked->objects.size(); ++i) {
          v1::TrackedObject& object = *response.add_objects();
          object.mutable_object()->Swap(
              scene.mutable_objects(static_cast<int>(i)));
          auto& neighbours = *object.mutable_object()
                                  ->mutable_recognition()
                                  ->mutable_neighbours();
          while (neighbours.size() > top_k) neighbours.RemoveLast();
          TrackToProto(tracked->objects[i], object);
        }
        scene.clear_objects();
        response.mutable_ended()->Assign(tracked->ended.begin(),
                                         tracked->ended.end());
        KeepLatest(request, response, *session);
        done(absl::OkStatus());
      });
}

void TrackingSessions::NoteDoubtful(
    const std::string& robot, const std::string& session,
    int64_t opened_unix_micros, const std::vector<TrackSummary>& tracks,
    const std::vector<std::string>& recognition_ids,
    const v1::RecognizeSceneResponse& scene) const {
  for (size_t i = 0; i < tracks.size() && i < recognition_ids.size(); ++i) {
    const TrackSummary& track = tracks[i];
    if (track.state != TrackState::kConfirmed || track.votes.size() < 2 ||
        !(track.votes[0].evidence > 0) || !(track.votes[1].evidence > 0)) {
      continue;
    }
    DoubtfulTrack doubtful;
    doubtful.key = absl::StrCat("track:", robot, ":", session, ":",
                                opened_unix_micros, ":", track.track_id);
    doubtful.label = track.fused_label;
    doubtful.usefulness =
        std::min(1.0, track.votes[1].evidence / track.votes[0].evidence);
    doubtful.recognition_id = recognition_ids[i];
    if (static_cast<int>(i) < scene.objects_size()) {
      for (const v1::Neighbour& n :
           scene.objects(static_cast<int>(i)).recognition().neighbours()) {
        doubtful.neighbours.push_back(
            {n.instance_id(), n.label(), n.distance()});
      }
    }
    doubtful_(robot, std::move(doubtful));
  }
}

void TrackingSessions::Release(const std::string& robot,
                               const std::string& name, const void* stream) {
  std::lock_guard<std::mutex> lock(mutex_);
  auto it = sessions_.find({robot, name});
  if (it != sessions_.end() && it->second->stream == stream) {
    sessions_.erase(it);
  }
}

void TrackingSessions::KeepLatest(const v1::TrackFrameRequest& request,
                                  const v1::TrackFrameResponse& response,
                                  Session& session) const {
  std::unique_lock<std::mutex> lock(session.mutex);
  // Frames finish in any order: only a later one replaces the latest.
  if (session.latest && session.latest->frame() > response.frame()) return;
  const bool watched = now_() < session.watched_until;
  lock.unlock();
  std::optional<v1::PointCloud> points;
  if (watched) points = WatchedPoints(request.scene().cloud());
  v1::TrackFrameResponse latest = response;
  lock.lock();
  if (session.latest && session.latest->frame() > response.frame()) return;
  session.latest = std::move(latest);
  session.latest_unix_micros = UnixMicros();
  session.latest_stamp = request.stamp();
  session.latest_cloud = std::move(points);
}

v1::SessionInfo TrackingSessions::InfoLocked(const Key& key,
                                             const Session& session) {
  v1::SessionInfo info;
  info.set_robot_id(key.first);
  info.set_session(key.second);
  info.set_opened_unix_micros(session.opened_unix_micros);
  info.set_frames(session.frames);
  info.set_last_stamp(session.latest_stamp);
  info.set_last_frame_unix_micros(session.latest_unix_micros);
  info.set_frame_id(session.posed ? session.fixed_frame : session.frame_id);
  info.set_tracks(static_cast<int32_t>(session.tracker.track_count()));
  int confirmed = 0;
  if (session.latest) {
    for (const v1::TrackedObject& object : session.latest->objects()) {
      confirmed += object.state() == v1::TRACK_STATE_CONFIRMED;
    }
  }
  info.set_confirmed(confirmed);
  info.set_streamed(session.stream != nullptr);
  return info;
}

std::vector<v1::SessionInfo> TrackingSessions::List(const std::string& robot) {
  std::vector<v1::SessionInfo> sessions;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    ExpireLocked(now_());
    for (const auto& [key, session] : sessions_) {
      if (!robot.empty() && key.first != robot) continue;
      std::lock_guard<std::mutex> session_lock(session->mutex);
      sessions.push_back(InfoLocked(key, *session));
    }
  }
  std::stable_sort(sessions.begin(), sessions.end(),
                   [](const v1::SessionInfo& a, const v1::SessionInfo& b) {
                     return a.last_frame_unix_micros() >
                            b.last_frame_unix_micros();
                   });
  return sessions;
}

absl::StatusOr<v1::GetSessionResponse> TrackingSessions::Get(
    const std::string& robot, const std::string& name, bool include_cloud,
    std::optional<uint64_t> after_frame) {
  if (absl::Status valid = ValidateSessionName(name); !valid.ok()) {
    return valid;
  }
  absl::StatusOr<std::shared_ptr<Session>> session = Find(robot, name);
  if (!session.ok()) return session.status();
  v1::GetSessionResponse response;
  std::lock_guard<std::mutex> lock((*session)->mutex);
  *response.mutable_info() = InfoLocked({robot, name}, **session);
  // Watching keeps the points, not the session: a frame still has to come.
  if (include_cloud) (*session)->watched_until = now_() + kWatchedFor;
  const std::optional<v1::TrackFrameResponse>& latest = (*session)->latest;
  if (!latest || (after_frame && latest->frame() <= *after_frame)) {
    return response;
  }
  *response.mutable_latest() = *latest;
  if (include_cloud && (*session)->latest_cloud) {
    *response.mutable_cloud() = *(*session)->latest_cloud;
  }
  return response;
}

absl::StatusOr<std::shared_ptr<TrackingSessions::Session>>
TrackingSessions::Find(const std::string& robot, const std::string& name) {
  std::lock_guard<std::mutex> lock(mutex_);
  ExpireLocked(now_());
  auto it = sessions_.find({robot, name});
  if (it == sessions_.end()) {
    return absl::NotFoundError(absl::StrCat(
        "session ", name,
        " is not open (never opened, expired, or its replica restarted)"));
  }
  return it->second;
}

absl::StatusOr<std::vector<ViewToTeach>> TrackingSessions::ViewsToTeach(
    const std::string& robot, const std::string& name, TrackId track_id,
    int count) {
  absl::StatusOr<std::shared_ptr<Session>> session = Find(robot, name);
  if (!session.ok()) return session.status();
  std::lock_guard<std::mutex> lock((*session)->mutex);
  return (*session)->tracker.ViewsToTeach(track_id, count);
}

absl::Status TrackingSessions::Taught(const std::string& robot,
                                      const std::string& name, TrackId track_id,
                                      const std::string& label) {
  absl::StatusOr<std::shared_ptr<Session>> session = Find(robot, name);
  if (!session.ok()) return session.status();
  std::lock_guard<std::mutex> lock((*session)->mutex);
  return (*session)->tracker.Taught(track_id, label);
}

size_t TrackingSessions::size() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return sessions_.size();
}

}  // namespace objmem::server
