#include "scene/scene_object.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <limits>

namespace objmem {

PointCloud ObjectPoints(const SceneCloud& scene,
                        const std::vector<int>& indices) {
  PointCloud object;
  object.xyz.reserve(3 * indices.size());
  if (scene.points.has_color()) object.rgb.reserve(3 * indices.size());
  for (int i : indices) {
    const auto at = static_cast<size_t>(i) * 3;
    object.xyz.insert(object.xyz.end(), scene.points.xyz.begin() + at,
                      scene.points.xyz.begin() + at + 3);
    if (scene.points.has_color()) {
      object.rgb.insert(object.rgb.end(), scene.points.rgb.begin() + at,
                        scene.points.rgb.begin() + at + 3);
    }
  }
  return object;
}

absl::StatusOr<PrincipalAxes> ObjectFrame(
    const PointCloud& object,
    const std::optional<std::array<float, 3>>& table_normal) {
  if (table_normal) return ComputeTableAlignedAxes(object, *table_normal);
  return ComputePrincipalAxes(object);
}

absl::StatusOr<SceneObjectGeometry> ComputeSceneObjectGeometry(
    const PointCloud& object, const PrincipalAxes& frame,
    const GoodOptions& good) {
  absl::StatusOr<GoodDescriptor> descriptor =
      ComputeGoodDescriptor(object, frame, good);
  if (!descriptor.ok()) return descriptor.status();
  SceneObjectGeometry geometry;
  geometry.min.fill(std::numeric_limits<float>::infinity());
  geometry.max.fill(-std::numeric_limits<float>::infinity());
  double sum[3] = {0, 0, 0};
  const size_t n = object.size();
  for (size_t i = 0; i < n; ++i) {
    for (int c = 0; c < 3; ++c) {
      const float v = object.xyz[3 * i + c];
      geometry.min[c] = std::min(geometry.min[c], v);
      geometry.max[c] = std::max(geometry.max[c], v);
      sum[c] += v;
    }
  }
  for (int c = 0; c < 3; ++c) {
    geometry.centroid[c] = static_cast<float>(sum[c] / static_cast<double>(n));
  }
  // transform's rotation maps the sensor frame to the box's axes (its rows
  // are the axes); the box's orientation is its inverse, whose columns are
  // the axes. GOOD's flips keep it a rotation in per-axis mode; the
  // reference mode may leave a reflection, made a rotation by flipping Z.
  Eigen::Matrix3f axes;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) axes(c, r) = descriptor->transform[4 * r + c];
  }
  if (axes.determinant() < 0) axes.col(2) = -axes.col(2);
  const Eigen::Quaternionf rotation(axes);
  geometry.box_orientation = {rotation.x(), rotation.y(), rotation.z(),
                              rotation.w()};
  geometry.box_center = descriptor->bbox_center;
  geometry.box_extents = descriptor->bbox_dimensions;
  return geometry;
}

}  // namespace objmem
