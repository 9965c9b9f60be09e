#ifndef OBJMEM_SCENE_TABLE_TOP_SEGMENTATION_H_
#define OBJMEM_SCENE_TABLE_TOP_SEGMENTATION_H_

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "cloud/scene_cloud.h"
#include "scene/scene_options.h"

namespace objmem {

// The plane the objects stand on, in the sensor frame.
struct SupportPlane {
  // a b c d of a·x + b·y + c·z + d = 0 with (a, b, c) of unit length and
  // pointing up: along SceneOptions::up when given, else toward the sensor.
  std::array<float, 4> coefficients;
  // Input points within plane_distance of it (in its segment).
  int64_t inliers = 0;
  // Its convex hull, the corners in order around it, on the plane.
  std::vector<std::array<float, 3>> hull;
};

// How long each step took (milliseconds).
struct SceneStageTimes {
  double voxels = 0;   // VoxelGrid
  double plane = 0;    // the support plane (each one tried) and its hull
  double objects = 0;  // the prism above it and the clusters in it
};

// A scene cut into its table and the objects on it.
struct TableTopSegmentation {
  // Set when a support plane was found.
  std::optional<SupportPlane> plane;
  // Why there is no plane or no object ("largest plane 812 points, fewer
  // than min_plane_points 10000"); empty when objects were found.
  std::string reason;
  // Each object's points as indices into the input cloud, ascending; the
  // objects nearest the sensor first (by centroid distance), at most
  // max_objects of them.
  std::vector<std::vector<int>> objects;
  // Clusters on the table beyond max_objects (not in `objects`).
  int objects_not_recognized = 0;
  // Clusters dropped for their size: fewer than min_object_voxels, more
  // than max_object_voxels.
  int too_small = 0;
  int too_large = 0;
  SceneStageTimes times;
};

// Finds the support plane of `scene` and the objects standing on it, as the
// paper's Object Detection and ORK's tabletop do, with PCL's modules, one
// step each: VoxelGrid (voxel_size); SACSegmentation for the largest plane
// (a perpendicular-plane model with `up`), tried again on the rest when
// nothing stands on it, up to three planes; its ConvexHull;
// ExtractPolygonalPrismData for the voxels between min_height and
// max_height above the hull; EuclideanClusterExtraction of those. Each
// object keeps every input point of its voxels that lies in the band.
// Organized and unorganized frames take this one path: on a real 640 × 480
// frame it is ten times faster than PCL's organized pipeline
// (integral-image normals, OrganizedMultiPlaneSegmentation, organized
// connected components), which also splits an object wherever a hole of
// NaN pixels crosses it (BENCHMARKS.md, "Scenes").
//
// No plane, or no object on it, is a successful answer with its reason.
// InvalidArgument naming the field for invalid options, for rgb that is not
// 3 values per point, or for width × height not matching the points.
// Thread-safe: a call shares no state with another (PCL's process-global
// console is quieted once, as the program starts); allocates per call.
absl::StatusOr<TableTopSegmentation> SegmentTableTop(
    const SceneCloud& scene, const SceneOptions& options);

}  // namespace objmem

#endif  // OBJMEM_SCENE_TABLE_TOP_SEGMENTATION_H_
