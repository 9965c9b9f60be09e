#ifndef OBJMEM_RECOGNITION_SHAPE_DESCRIPTOR_H_
#define OBJMEM_RECOGNITION_SHAPE_DESCRIPTOR_H_

#include <string_view>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "cloud/point_cloud.h"
#include "recognition/good_descriptor.h"

namespace objmem {

// The shape descriptors the paper compares, selectable by name.
enum class ShapeDescriptorKind { kGood, kEsf, kVfh };

std::string_view ShapeDescriptorName(ShapeDescriptorKind kind);
absl::StatusOr<ShapeDescriptorKind> ParseShapeDescriptor(std::string_view name);

struct ShapeDescriptorOptions {
  ShapeDescriptorKind kind = ShapeDescriptorKind::kGood;
  GoodOptions good;                 // used when kind == kGood
  double vfh_normal_radius = 0.06;  // metres, > 0; used when kind == kVfh

  bool operator==(const ShapeDescriptorOptions&) const = default;
};

// InvalidArgument naming the field when an option is out of range.
absl::Status ValidateShapeDescriptorOptions(
    const ShapeDescriptorOptions& options);

// The number of values the descriptor has: 3·bins² for GOOD, 640 for ESF,
// 308 for VFH.
int ShapeDescriptorSize(const ShapeDescriptorOptions& options);

// The descriptor of a cloud that came from PrepareCloud. InvalidArgument for
// invalid options or a degenerate cloud. Note that ESF samples point triples
// with PCL's time-seeded rand(): it is not deterministic. With `good_frame`
// (ComputeTableAlignedAxes), GOOD is built on that frame instead of the
// cloud's principal axes; ESF and VFH have no frame and ignore it.
absl::StatusOr<std::vector<float>> ComputeShapeDescriptor(
    const PointCloud& cloud, const ShapeDescriptorOptions& options,
    const PrincipalAxes* good_frame = nullptr);

}  // namespace objmem

#endif  // OBJMEM_RECOGNITION_SHAPE_DESCRIPTOR_H_
