#ifndef OBJMEM_EVALUATION_TRACKING_EVALUATION_H_
#define OBJMEM_EVALUATION_TRACKING_EVALUATION_H_

#include <string>
#include <string_view>
#include <vector>

#include "absl/status/statusor.h"
#include "evaluation/evaluation_dataset.h"
#include "evaluation/synthetic_scene.h"
#include "evaluation/tracking_metrics.h"
#include "recognition/recognition_options.h"
#include "scene/scene_options.h"
#include "tracking/tracker_options.h"

namespace objmem {

// What happens in a synthetic sequence. Every one has fresh sensor noise in
// each frame and its objects on fixed spots of the table.
enum class TrackingScenario {
  kStill,      // a fixed camera, nothing moves
  kArc,        // the camera on an arc of 60° around the table, posed
  kOcclusion,  // a fixed camera; a box (a hand) passes in front
  kComeAndGo,  // one object taken away halfway, another put down
  kMoved,      // one object picked up for a sixth of the frames and put
               // down on another spot
};
const char* TrackingScenarioName(TrackingScenario scenario);  // "still", ...
// Every scenario, in the order above: the one list of them.
const std::vector<TrackingScenario>& TrackingScenarios();
// The scenario of a name; InvalidArgument naming it and every name.
absl::StatusOr<TrackingScenario> ParseTrackingScenario(std::string_view name);

// What both tracking evaluations' synthetic sequences are made of.
struct SequenceOptions {
  int sequences = 10;   // >= 1
  int frames = 30;      // per sequence, >= 2
  int objects = 4;      // 1 to 6
  int folds = 10;       // a sequence's views from one fold; its memory the
                        // rest
  double rate_hz = 15;  // > 0: the stamps' spacing
  uint64_t seed = 1;
  SensorModel sensor;
  SceneOptions segmentation;
  RecognitionOptions recognition;
  TrackerOptions tracking;
};

// Sequence s is scenarios[s % size].
struct TrackingEvaluationOptions : SequenceOptions {
  double pose_noise = 0;  // metres (>= 0): the camera positions the
                          // tracker is given, off by this σ per axis
  std::vector<TrackingScenario> scenarios = TrackingScenarios();
  // The memories taught each view as a robot teaches
  // (TeachAsSeenOnTheTable with the sequences' seed and sensor). Off: the
  // dataset's views as they are.
  bool teach_from_scenes = false;
};

struct TrackingEvaluationResult {
  TrackingMetrics all;
  // With teach_from_scenes: the views not found whole alone on the table.
  int not_taught = 0;
  // Per scenario that ran, in `scenarios`' order.
  std::vector<std::pair<TrackingScenario, TrackingMetrics>> by_scenario;
};

// The tracking evaluation: `sequences` synthetic sequences
// (RenderSyntheticScene, frame after frame) of `objects` views each from
// one fold of a stratified k-fold split, each frame segmented and described
// (DetectSceneObjects), each object answered by a 1-NN memory of the other
// folds (its fusion_neighbours nearest), and the frame tracked by a Tracker
// of its own per sequence; the outputs matched to the rendered truth and
// measured (MeasureTracking). An object fewer than min_object_voxels
// voxels of it visible is not counted. InvalidArgument naming the option
// out of range.
absl::StatusOr<TrackingEvaluationResult> EvaluateTracking(
    const EvaluationDataset& dataset, const TrackingEvaluationOptions& options);

// What teaching a track K views buys over one (issue 43 §2). Per
// sequence, one object's category is held out of its memory (the other
// folds' views), so that it starts unknown. Sequence A: a camera on the
// arc, the held-out object shown frame by frame as its fold's views of
// that category in turn (the object seen from its sides), the others
// still; at the end of frame teach_at its track is taught with K of its
// views (Tracker::ViewsToTeach, the memory's Teach). Sequence B, later: a
// fresh tracker, the arc again, the same object as the rest of its
// category's views in the fold (A's, when the fold holds one). Measured on B
// for the held-out object: the first frame its fused label is right, and how
// often it is.
struct TrackTeachingOptions : SequenceOptions {
  TrackTeachingOptions() { sequences = 20; }
  // frames: of A and of B; objects: the held-out one first.
  int teach_at = 10;  // A's frame (from 0) after which the track is taught
  std::vector<int> views_taught = {1, kDefaultTrackViewsTaught};  // K
};

struct TrackTeachingRow {
  int views_taught = 0;          // K asked
  double views_stored = 0;       // mean per sequence (a track keeps fewer)
  int sequences = 0;             // where A's track could be taught
  int became_right = 0;          // sequences where B's fused label was
                                 // right at some frame
  double first_right_frame = 0;  // mean of those first frames (from 0)
  double fused_right = 0;        // of B's frames where the object was found
  double frame_right = 0;        // the same for each frame's own answer
};

// One row per K in views_taught, in order; every K sees the same sequences.
// InvalidArgument naming the option out of range.
absl::StatusOr<std::vector<TrackTeachingRow>> EvaluateTrackTeaching(
    const EvaluationDataset& dataset, const TrackTeachingOptions& options);

}  // namespace objmem

#endif  // OBJMEM_EVALUATION_TRACKING_EVALUATION_H_
