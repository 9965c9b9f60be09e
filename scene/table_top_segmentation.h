#ifndef OBJMEM_SCENE_TABLE_TOP_SEGMENTATION_H_
#define OBJMEM_SCENE_TABLE_TOP_SEGMENTATION_H_

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "absl/status/statusor.h"
#include "cloud/scene_cloud.h"
#include "scene/scene_options.h"

namespace objmem {

// How far the table's surface strays from its plane as the sensor sees it,
// by range (metres from the sensor), in bands of kBand: the robust spread
// (1.4826 × the median absolute deviation, so that the objects' bottoms on
// the table do not count) of the table's voxels about the plane in each.
// It grows with range on every depth camera (a Kinect's σ with the square
// of depth, Nguyen et al. 2012; a stereo camera's as z² / (focal length ×
// baseline)), and faster where the table is seen at a grazing angle, at
// its far edge; measured band by band, it needs no sensor model. A band
// with fewer than 30 voxels takes the larger spread of its nearest
// measured bands on either side; ranges beyond the measured ones take the
// nearest's.
struct HeightNoise {
  static constexpr double kBand = 0.1;  // metres of range
  std::vector<double> spread;           // metres, band i from i·kBand
  // The spread at `range`; 0 when nothing was measured.
  double At(double range) const;
};

// The plane the objects stand on, in the sensor frame.
struct SupportPlane {
  // a b c d of a·x + b·y + c·z + d = 0 with (a, b, c) of unit length and
  // pointing up: along SceneOptions::up when given, else toward the sensor.
  std::array<float, 4> coefficients;
  // Input points within plane_distance of it (in its segment).
  int64_t inliers = 0;
  // Its convex hull, the corners in order around it, on the plane.
  std::vector<std::array<float, 3>> hull;
  // The spread of its voxels about it, which sets the band's floor:
  // objects start at min_height_sigmas × noise.At(range), clamped to
  // [min_height, min_height_cap].
  HeightNoise noise;
};

// How long each step took (milliseconds).
struct SceneStageTimes {
  double voxels = 0;   // VoxelGrid
  double plane = 0;    // the support plane (each one tried) and its hull
  double objects = 0;  // the prism above it and the clusters in it
};

// An object cut where two convex surfaces meet in a concave crease: two or
// more parts (none when it is one convex whole), each of at least
// min_object_voxels voxels and ascending, together the object's points;
// and the pairs of parts that touch (a < b, each pair once).
struct ObjectParts {
  std::vector<std::vector<int>> points;
  std::vector<std::pair<int, int>> adjacent;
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
  // With split_touching, for each object (in `objects`' order) the parts
  // LCCP cuts it into where its surface is concave; no parts for an object
  // that is one convex whole. Proposals: DetectSceneObjects decides which
  // of them stand alone. Empty without split_touching.
  std::vector<ObjectParts> parts;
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
// the table's HeightNoise from its voxels; ExtractPolygonalPrismData for
// the voxels between the band's floor and max_height above the hull (the
// floor at each voxel's range: min_height_sigmas × sigma(range) clamped
// to [min_height, min_height_cap]); EuclideanClusterExtraction of those
// (with split_touching, each cluster's SupervoxelClustering and
// LCCPSegmentation proposing its parts). Each
// object keeps every input point of its voxels that lies in the band at its
// range. Organized and unorganized frames take this one path: on a real 640 ×
// 480 frame it is ten times faster than PCL's organized pipeline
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
