#include "recognition/object_view.h"

#include "recognition/cloud_validation.h"

namespace objmem {

absl::StatusOr<ObjectView> DescribeObjectView(
    PointCloud cloud, const RecognitionOptions& options) {
  absl::StatusOr<PointCloud> prepared = PrepareCloud(std::move(cloud));
  if (!prepared.ok()) return prepared.status();
  return DescribePreparedCloud(*prepared, options);
}

absl::StatusOr<ObjectView> DescribePreparedCloud(
    const PointCloud& prepared, const RecognitionOptions& options,
    const PrincipalAxes* good_frame) {
  if (absl::Status valid = ValidateRecognitionOptions(options); !valid.ok()) {
    return valid;
  }
  ObjectView view;
  if (options.color.space != ColorSpace::kNone) {
    absl::StatusOr<std::vector<float>> color =
        ComputeColorDescriptor(prepared, options.color);
    if (!color.ok()) return color.status();
    view.color = *std::move(color);
  }
  absl::StatusOr<std::vector<float>> shape =
      ComputeShapeDescriptor(prepared, options.shape, good_frame);
  if (!shape.ok()) return shape.status();
  view.shape = *std::move(shape);
  return view;
}

}  // namespace objmem
