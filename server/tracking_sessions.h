#ifndef OBJMEM_SERVER_TRACKING_SESSIONS_H_
#define OBJMEM_SERVER_TRACKING_SESSIONS_H_

#include <chrono>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "objmem/v1/perceptual_memory.pb.h"
#include "recognition/recognition_options.h"
#include "server/scene_recognizer.h"
#include "server/sighting_recorder.h"
#include "tracking/tracker.h"
#include "tracking/tracker_options.h"

namespace objmem::server {

// The bounds of a replica's tracking sessions (each a server flag).
struct SessionLimits {
  // Sessions open at once on this replica: 64, four robots' cameras
  // sixteen times over.
  int max_sessions = 64;
  // A session no frame reached for this long ends (a stream's session ends
  // with its stream instead): 60 s, long enough for a robot to pause and
  // resume its camera, short enough that an abandoned one frees its memory
  // within a minute.
  std::chrono::seconds idle_timeout{60};
};

// The longest session name, and its alphabet: letters, digits, '.', '_',
// '-'.
inline constexpr size_t kMaxSessionNameBytes = 64;

// Every tracking session of one replica: a robot camera's frames (through
// SceneRecognizer, with the neighbours fusion asks for), each session's
// Tracker, and the frames' answers. A session is the calling robot's and
// named by it (one robot's "kitchen" is not another's); it opens with its
// first frame and lives in this replica's RAM only: a restart ends it and
// the client's next frame opens it afresh (session_opened). Each frame's
// confirmed tracks with a fused label are noted as sightings
// (SightingRecorder), in the frame its answer's geometry is in.
//
// Thread-safe. Frames of different sessions are recognized and tracked at
// once; one session's frames are recognized at once too, and tracked one at
// a time in the order their recognitions finish (a frame whose stamp is
// older than the last tracked one is refused). `done` runs on the thread
// that finished the frame's recognition (SceneRecognizer's contract), or on
// the calling thread when the frame is refused before it.
class TrackingSessions {
 public:
  using Clock = std::chrono::steady_clock;
  using Done = std::function<void(const absl::Status&)>;

  // A confirmed track whose views vote for more than one category, as its
  // frame left it: for the review queue, which keeps the most useful.
  struct DoubtfulTrack {
    std::string key;    // one per track of a session
    std::string label;  // the fused label
    // The second category's vote over the first's, in (0, 1]: 1 for a tie.
    double usefulness = 0;
    std::string recognition_id;         // this frame's view of it (cached)
    std::vector<Neighbour> neighbours;  // that view's
  };
  using OnDoubtfulTrack =
      std::function<void(const std::string& robot, DoubtfulTrack track)>;

  // `scenes` and `sightings` must outlive the sessions; `recognition` is
  // the memory's options (its distance compares views); `defaults` must be
  // valid (ValidateTrackerOptions). `doubtful`, when set, is called after a
  // frame, for each of its doubtful tracks, on the thread that finished the
  // frame (as `done`), outside the session's lock; it must not block.
  TrackingSessions(SceneRecognizer& scenes, SightingRecorder& sightings,
                   const RecognitionOptions& recognition, SessionLimits limits,
                   const TrackerOptions& defaults,
                   OnDoubtfulTrack doubtful = {},
                   std::function<Clock::time_point()> now = Clock::now);

  // One frame of `robot`'s session request.session() (opened by it when
  // none is open), answered into `response` (both valid until `done`),
  // each object's top_k nearest (checked by the caller). `stream` is the
  // TrackScenes stream that owns the session (nullptr for TrackFrame): a
  // stream's session is its own while the stream lasts (AlreadyExists for
  // any other caller), and Release ends it.
  //
  // InvalidArgument naming the field for a bad session name, stamp, pose,
  // option or frame, and for a frame that does not continue its session
  // (a stamp that goes back, another width or height, a pose where its
  // first frame had none or the reverse, another frame_id);
  // FailedPrecondition when its options differ from the session's;
  // ResourceExhausted naming --max-sessions when a new session would pass
  // it; the frame's own status otherwise (SceneRecognizer). A refused frame
  // changes nothing.
  void Track(const std::string& robot, const v1::TrackFrameRequest& request,
             int top_k, const void* stream, v1::TrackFrameResponse& response,
             Done done);

  // Ends `robot`'s session `name` if `stream` owns it.
  void Release(const std::string& robot, const std::string& name,
               const void* stream);

  // The views to teach `robot`'s track (Tracker::ViewsToTeach); NotFound
  // naming the session when it is not open (never opened, expired, or its
  // replica restarted), or naming the track.
  absl::StatusOr<std::vector<ViewToTeach>> ViewsToTeach(
      const std::string& robot, const std::string& name, TrackId track_id,
      int count);
  // The track was taught `label` (Tracker::Taught); NotFound as above.
  absl::Status Taught(const std::string& robot, const std::string& name,
                      TrackId track_id, const std::string& label);

  // The sessions open now (only `robot`'s when not empty), the latest
  // frame first.
  std::vector<v1::SessionInfo> List(const std::string& robot);
  // `robot`'s session `name` as its latest frame left it, for a person who
  // watches it: the latest answer when it is newer than `after_frame`, and
  // with `include_cloud` that frame's points (kWatchedPoints at most). A
  // call with include_cloud makes the session keep each frame's points for
  // kWatchedFor. NotFound as ViewsToTeach.
  absl::StatusOr<v1::GetSessionResponse> Get(
      const std::string& robot, const std::string& name, bool include_cloud,
      std::optional<uint64_t> after_frame);
  static constexpr size_t kWatchedPoints = 100'000;
  static constexpr std::chrono::seconds kWatchedFor{10};

  // Sessions open now.
  size_t size() const;

 private:
  // Calls doubtful_ for each of a frame's doubtful tracks (`tracks` and
  // `recognition_ids` one per object of `scene`, in order).
  void NoteDoubtful(const std::string& robot, const std::string& session,
                    int64_t opened_unix_micros,
                    const std::vector<TrackSummary>& tracks,
                    const std::vector<std::string>& recognition_ids,
                    const v1::RecognizeSceneResponse& scene) const;
  struct Session {
    Session(const TrackerOptions& options, const RecognitionOptions& memory)
        : options(options), tracker(options, memory) {}
    std::mutex mutex;  // the tracker and everything below
    const TrackerOptions options;
    Tracker tracker;
    const void* stream = nullptr;
    bool posed = false;
    uint32_t width = 0;
    uint32_t height = 0;
    std::string frame_id;
    std::string fixed_frame;
    uint64_t frames = 0;  // tracked
    Clock::time_point last_used;
    // Tells this session's sightings from those of a session of the same
    // name opened before or after.
    int64_t opened_unix_micros = 0;
    // The latest frame answered (its frame number is latest.frame()), when
    // and at what stamp, and while someone watches its points.
    std::optional<v1::TrackFrameResponse> latest;
    int64_t latest_unix_micros = 0;
    double latest_stamp = 0;
    Clock::time_point watched_until{};
    std::optional<v1::PointCloud> latest_cloud;
  };
  using Key = std::pair<std::string, std::string>;  // robot, name

  // The session a frame continues or opens (and whether it opened it), or
  // why the frame cannot be its next.
  absl::StatusOr<std::pair<std::shared_ptr<Session>, bool>> Attach(
      const std::string& robot, const v1::TrackFrameRequest& request,
      const void* stream);
  // NotFound naming the session when it is not open (or has just expired).
  absl::StatusOr<std::shared_ptr<Session>> Find(const std::string& robot,
                                                const std::string& name);
  // Ends the sessions idle too long (with mutex_ held).
  void ExpireLocked(Clock::time_point now);
  // Keeps the frame's answer as the session's latest (unless a later frame
  // finished first), with its points while someone watches.
  void KeepLatest(const v1::TrackFrameRequest& request,
                  const v1::TrackFrameResponse& response,
                  Session& session) const;
  // The session's summary (with its mutex held).
  static v1::SessionInfo InfoLocked(const Key& key, const Session& session);

  SceneRecognizer& scenes_;
  SightingRecorder& sightings_;
  const RecognitionOptions recognition_;
  const SessionLimits limits_;
  const TrackerOptions defaults_;
  const OnDoubtfulTrack doubtful_;
  const std::function<Clock::time_point()> now_;
  mutable std::mutex mutex_;  // sessions_
  std::map<Key, std::shared_ptr<Session>> sessions_;
};

}  // namespace objmem::server

#endif  // OBJMEM_SERVER_TRACKING_SESSIONS_H_
