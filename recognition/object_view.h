#ifndef OBJMEM_RECOGNITION_OBJECT_VIEW_H_
#define OBJMEM_RECOGNITION_OBJECT_VIEW_H_

#include <vector>

#include "absl/status/statusor.h"
#include "cloud/point_cloud.h"
#include "recognition/color_descriptor.h"
#include "recognition/recognition_options.h"

namespace objmem {

// The representation of one object view: its shape descriptor and, when a
// colour space is configured, its colour descriptor
// (ColorDescriptorSize values; empty without a colour space).
struct ObjectView {
  std::vector<float> shape;
  std::vector<float> color;
};

// Validates the cloud (PrepareCloud: non-finite points dropped, at least
// kMinPoints required), then describes it under `options`. InvalidArgument,
// naming the field and the limit, for a malformed or degenerate cloud, for
// invalid options, or for a cloud without colour when a colour space is
// configured. The cloud is taken by value: callers move it in.
absl::StatusOr<ObjectView> DescribeObjectView(
    PointCloud cloud, const RecognitionOptions& options);

// The same for a cloud that already came from PrepareCloud, for callers that
// keep the prepared cloud (the server stores it): no copy, no second pass.
// `good_frame` as for ComputeShapeDescriptor.
absl::StatusOr<ObjectView> DescribePreparedCloud(
    const PointCloud& prepared, const RecognitionOptions& options,
    const PrincipalAxes* good_frame = nullptr);

}  // namespace objmem

#endif  // OBJMEM_RECOGNITION_OBJECT_VIEW_H_
