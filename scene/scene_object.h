#ifndef OBJMEM_SCENE_SCENE_OBJECT_H_
#define OBJMEM_SCENE_SCENE_OBJECT_H_

#include <array>
#include <cstdint>
#include <optional>
#include <vector>

#include "absl/status/statusor.h"
#include "cloud/point_cloud.h"
#include "cloud/scene_cloud.h"
#include "recognition/good_descriptor.h"

namespace objmem {

// Where an object found in a scene is and how large it is, in the sensor
// frame: what a robot needs to reach for it.
struct SceneObjectGeometry {
  std::array<float, 3> centroid;
  // The axis-aligned box of its points.
  std::array<float, 3> min;
  std::array<float, 3> max;
  // The oriented box along GOOD's disambiguated reference frame: its centre,
  // the rotation from the box's axes to the sensor frame as a unit
  // quaternion (x, y, z, w) and its side lengths along those axes.
  std::array<float, 3> box_center;
  std::array<float, 4> box_orientation;
  std::array<float, 3> box_extents;
};

// The object's points (and colours) taken from the scene by index, in
// index order. The indices must be valid and their points finite (as
// SegmentTableTop's are).
PointCloud ObjectPoints(const SceneCloud& scene,
                        const std::vector<int>& indices);

// The frame an object's pose and GOOD description are built on: the
// paper's table-aligned frame when `table_normal` is given
// (ComputeTableAlignedAxes), else the object's own principal axes
// (ComputePrincipalAxes). InvalidArgument for a degenerate object.
absl::StatusOr<PrincipalAxes> ObjectFrame(
    const PointCloud& object,
    const std::optional<std::array<float, 3>>& table_normal);

// The object's geometry from its points and its frame (ObjectFrame), with
// GOOD's sign disambiguation under `good`. InvalidArgument for invalid
// options.
absl::StatusOr<SceneObjectGeometry> ComputeSceneObjectGeometry(
    const PointCloud& object, const PrincipalAxes& frame,
    const GoodOptions& good);

}  // namespace objmem

#endif  // OBJMEM_SCENE_SCENE_OBJECT_H_
