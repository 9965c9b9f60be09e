#include "scene/scene_detection.h"

#include <chrono>

#include "recognition/cloud_validation.h"

namespace objmem {

absl::StatusOr<DetectedScene> DetectSceneObjects(
    const SceneCloud& scene, const SceneOptions& options,
    const RecognitionOptions& recognition) {
  if (recognition.color.space != ColorSpace::kNone &&
      !scene.points.has_color() && scene.size() > 0) {
    return absl::InvalidArgumentError(
        "cloud.rgb is empty; the memory describes colour, so a scene needs "
        "3 rgb values per point");
  }
  absl::StatusOr<TableTopSegmentation> segmentation =
      SegmentTableTop(scene, options);
  if (!segmentation.ok()) return segmentation.status();
  const auto start = std::chrono::steady_clock::now();
  DetectedScene detected;
  const GoodOptions good = recognition.shape.kind == ShapeDescriptorKind::kGood
                               ? recognition.shape.good
                               : GoodOptions{};
  std::optional<std::array<float, 3>> table_normal;
  if (options.table_aligned_frame && segmentation->plane) {
    const auto& c = segmentation->plane->coefficients;
    table_normal = std::array<float, 3>{c[0], c[1], c[2]};
  }
  for (size_t k = 0; k < segmentation->objects.size(); ++k) {
    DetectedObject object;
    object.indices = std::move(segmentation->objects[k]);
    absl::StatusOr<PointCloud> prepared =
        PrepareCloud(ObjectPoints(scene, object.indices));
    absl::StatusOr<PrincipalAxes> frame =
        prepared.ok() ? ObjectFrame(*prepared, table_normal)
                      : absl::StatusOr<PrincipalAxes>(prepared.status());
    absl::StatusOr<ObjectView> view =
        frame.ok() ? DescribePreparedCloud(*prepared, recognition,
                                           table_normal ? &*frame : nullptr)
                   : absl::StatusOr<ObjectView>(frame.status());
    absl::StatusOr<SceneObjectGeometry> geometry =
        view.ok() ? ComputeSceneObjectGeometry(*prepared, *frame, good)
                  : absl::StatusOr<SceneObjectGeometry>(view.status());
    if (!geometry.ok()) {
      ++detected.objects_not_described;
      continue;
    }
    object.cloud = *std::move(prepared);
    object.view = *std::move(view);
    object.geometry = *geometry;
    detected.objects.push_back(std::move(object));
  }
  segmentation->objects.clear();
  detected.segmentation = *std::move(segmentation);
  detected.describe_ms = std::chrono::duration<double, std::milli>(
                             std::chrono::steady_clock::now() - start)
                             .count();
  return detected;
}

}  // namespace objmem
