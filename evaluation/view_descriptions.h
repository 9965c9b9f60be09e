#ifndef OBJMEM_EVALUATION_VIEW_DESCRIPTIONS_H_
#define OBJMEM_EVALUATION_VIEW_DESCRIPTIONS_H_

#include <utility>
#include <vector>

#include "absl/status/statusor.h"
#include "cloud/point_cloud.h"
#include "recognition/color_descriptor.h"
#include "recognition/recognition_options.h"
#include "recognition/shape_descriptor.h"

namespace objmem {

// A dataset's views described once for all the evaluations' configurations
// that share a description, on all cores (WorkerPool::Shared). Each returns
// one descriptor per cloud, in order, or InvalidArgument naming the first
// view that cannot be described ("view 12 cannot be described: ...").
absl::StatusOr<std::vector<std::vector<float>>> DescribeShapes(
    const std::vector<PointCloud>& clouds,
    const ShapeDescriptorOptions& options);
// Without a colour space every view's colour is empty.
absl::StatusOr<std::vector<std::vector<float>>> DescribeColors(
    const std::vector<PointCloud>& clouds, const ColorOptions& options);

// The colour descriptors of the views under each distinct colour
// description of a sweep of configurations: computed once per description,
// looked up by ColorOptions (operator==).
class ColorDescriptions {
 public:
  // Errors as DescribeColors.
  static absl::StatusOr<ColorDescriptions> Compute(
      const std::vector<PointCloud>& clouds,
      const std::vector<RecognitionOptions>& configurations);

  // The views' colours under `options`, which one of the configurations
  // must have had.
  const std::vector<std::vector<float>>& Of(const ColorOptions& options) const;

 private:
  std::vector<std::pair<ColorOptions, std::vector<std::vector<float>>>> colors_;
};

}  // namespace objmem

#endif  // OBJMEM_EVALUATION_VIEW_DESCRIPTIONS_H_
