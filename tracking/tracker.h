#ifndef OBJMEM_TRACKING_TRACKER_H_
#define OBJMEM_TRACKING_TRACKER_H_

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "memory/perceptual_memory.h"
#include "recognition/object_view.h"
#include "recognition/recognition_options.h"
#include "scene/scene_object.h"
#include "tracking/camera_pose.h"
#include "tracking/label_fusion.h"
#include "tracking/tracker_options.h"

namespace objmem {

// tentative: seen in fewer than confirm_frames frames; confirmed: seen
// enough and in this frame; lost: confirmed, not seen in this frame.
enum class TrackState { kTentative, kConfirmed, kLost };
const char* TrackStateName(TrackState state);  // "tentative", ...

using TrackId = int64_t;

// One object of a frame, as the scene room found it and the memory
// answered it.
struct TrackedView {
  SceneObjectGeometry geometry;  // in the camera frame
  ObjectView view;
  RecognitionResult recognition;
  // The caller's handle of this view's points (the server's recognition
  // id), returned by ViewsToTeach; empty when the caller keeps none.
  std::string view_ref;
};

// A track as a frame leaves it.
struct TrackSummary {
  TrackId track_id = 0;
  TrackState state = TrackState::kTentative;
  int frames_seen = 0;
  double first_stamp = 0;
  double last_stamp = 0;
  SceneObjectGeometry geometry;  // in the fixed frame, as last seen
  std::string fused_label;       // empty until a view spoke for a category
  double confidence = 0;
  std::vector<CategoryEvidence> votes;
  // This frame's object took the track up again outside the gate, by its
  // views (re-identification).
  bool reidentified = false;
};

// A kept view of a track, to teach it by: the caller's handle of its points
// (TrackedView::view_ref) and the stamp of the frame it was seen in.
struct ViewToTeach {
  std::string view_ref;
  double stamp = 0;
};

struct TrackedFrame {
  // One per view given, in their order.
  std::vector<TrackSummary> objects;
  // The tracks that ended in this frame (lost too long, tentative and not
  // seen, or made room for new ones), ascending.
  std::vector<TrackId> ended;
};

// Multi-object tracking of one camera's frames (a session): each frame's
// objects are associated one-to-one with the live and lost tracks
// (AssignLeastCost over the gated pairs, centroid distance and descriptor
// distance), the rest re-identify a track by their views or start new
// tentative ones, and each track's label is fused from all its views
// (LabelFusion). Track ids start at 1, are unique in the tracker and never
// reused.
//
// Not thread-safe: one per session, one frame at a time (the session
// serializes its frames).
class Tracker {
 public:
  // `options` must be valid (ValidateTrackerOptions); `recognition` is the
  // memory's (its distance compares views).
  Tracker(const TrackerOptions& options, const RecognitionOptions& recognition)
      : options_(options), recognition_(recognition) {}
  Tracker(const Tracker&) = delete;
  Tracker& operator=(const Tracker&) = delete;

  // The next frame, taken at `stamp` (seconds) by a camera at `pose` in the
  // fixed frame (none: the camera is the fixed frame). InvalidArgument
  // naming the field for a stamp that is not finite or goes back, an
  // invalid pose, or more views than max_tracks; the tracker is then
  // unchanged.
  absl::StatusOr<TrackedFrame> Update(double stamp,
                                      const std::optional<CameraPose>& pose,
                                      std::vector<TrackedView> views);

  // Up to `count` of the track's kept views, chosen unlike one another
  // (the first is the latest view, each next the farthest from those
  // chosen), for teaching the track. NotFound naming the track when no
  // such track is kept (never made, or ended); InvalidArgument for
  // count < 1.
  absl::StatusOr<std::vector<ViewToTeach>> ViewsToTeach(TrackId track_id,
                                                        int count) const;

  // The track was taught `label` (LabelFusion::Teach). NotFound as above.
  absl::Status Taught(TrackId track_id, const std::string& label);

  // The tracks kept, live and lost.
  size_t track_count() const { return tracks_.size(); }
  // How many views the tracks keep in all (what the session's memory
  // holds, beside the fusion windows).
  size_t view_count() const;

 private:
  struct KeptView {
    ObjectView view;
    ViewToTeach taught_by;
  };
  struct Track {
    Track(TrackId id, const TrackerOptions& options)
        : fusion(options.fusion_window, options.fusion_hysteresis) {
      summary.track_id = id;
    }
    TrackSummary summary;
    // The object as last seen whole (in the fixed frame): a view inside its
    // box is a part of it (partly hidden) and leaves it as it was, so that
    // the part a hand uncovers next is gated by the whole object, not by
    // the part seen last.
    SceneObjectGeometry whole{};
    int missed_frames = 0;
    // The latest view, and its distance to each kept view.
    KeptView latest;
    std::vector<float> latest_distances;
    // Unlike one another: a new view replaces the one nearest to the others
    // when it is farther from them than that one is.
    std::vector<KeptView> views;
    std::vector<std::vector<float>> distances;  // [i][j] between views i, j
    LabelFusion fusion;
  };

  float Distance(const ObjectView& a, const ObjectView& b) const;
  double AssociationCost(const Track& track,
                         const SceneObjectGeometry& geometry,
                         const TrackedView& view) const;
  double ReidentificationCost(const Track& track,
                              const TrackedView& view) const;
  void Observe(Track& track, double stamp, const SceneObjectGeometry& geometry,
               TrackedView view);
  void Keep(Track& track, KeptView view);
  Track* Find(TrackId track_id);
  const Track* Find(TrackId track_id) const;

  const TrackerOptions options_;
  const RecognitionOptions recognition_;
  std::vector<Track> tracks_;  // by ascending id
  TrackId next_id_ = 1;
  std::optional<double> last_stamp_;
};

}  // namespace objmem

#endif  // OBJMEM_TRACKING_TRACKER_H_
