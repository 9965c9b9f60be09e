#ifndef OBJMEM_SCENE_SCENE_DETECTION_H_
#define OBJMEM_SCENE_SCENE_DETECTION_H_

#include <functional>
#include <optional>
#include <vector>

#include "absl/status/statusor.h"
#include "cloud/point_cloud.h"
#include "cloud/scene_cloud.h"
#include "recognition/object_view.h"
#include "recognition/recognition_options.h"
#include "scene/scene_object.h"
#include "scene/scene_options.h"
#include "scene/table_top_segmentation.h"

namespace objmem {

// One object found on the table, ready to be recognized.
struct DetectedObject {
  std::vector<int> indices;  // into the scene, ascending
  // Its points as PrepareCloud returns them: exactly the cloud a Recognize
  // of this object would have sent.
  PointCloud cloud;
  ObjectView view;
  SceneObjectGeometry geometry;
};

// A scene's table and the objects on it, each described.
struct DetectedScene {
  // The plane, the reason and the counts; its `objects` are moved into
  // `objects` below (same order).
  TableTopSegmentation segmentation;
  std::vector<DetectedObject> objects;
  // Objects cut into their parts (split_touching): each counts once here,
  // its parts each in `objects`.
  int objects_split = 0;
  // Objects whose description failed (no reference frame: their points on
  // one line), left out of `objects`.
  int objects_not_described = 0;
  double describe_ms = 0;
};

// How near a memory knows an object found (its view): the distance to its
// nearest instance (the memory's distance function), or nullopt when it
// knows none; or the search's error.
using NearestDistance =
    std::function<absl::StatusOr<std::optional<float>>(const DetectedObject&)>;

// The paper's Object Detection and Object Representation for a whole
// frame: SegmentTableTop, then each object's points described under
// `recognition` exactly as DescribePreparedCloud describes a single view
// (or, with options.table_aligned_frame and GOOD, on the table-aligned
// frame), and its geometry from GOOD's reference frame (the memory's GOOD
// options, or the defaults for another descriptor).
//
// With options.split_touching and `nearest`, an object the segmentation
// proposes parts for is replaced, in its place, by the groups of its parts
// the memory knows best (each described alike): a group costs its points
// times its distance under `nearest`; touching groups are joined while a
// join lowers the cost, and the groups left replace the object when they
// cost at least a tenth less than it. Without `nearest`, proposals are
// never taken. Its error is the call's.
//
// An object that cannot be described (its points on one line) is counted
// in objects_not_described, not an error: the rest of the frame is still
// answered. InvalidArgument naming the field for invalid options or a malformed
// scene, and when the memory describes colour and the scene has none.
// Thread-safe; runs on the calling thread (`nearest` too).
absl::StatusOr<DetectedScene> DetectSceneObjects(
    const SceneCloud& scene, const SceneOptions& options,
    const RecognitionOptions& recognition,
    const NearestDistance& nearest = nullptr);

}  // namespace objmem

#endif  // OBJMEM_SCENE_SCENE_DETECTION_H_
