#include "recognition/shape_descriptor.h"

#include <cmath>

#include "absl/strings/str_cat.h"
#include "recognition/pcl_baseline_descriptors.h"

namespace objmem {

std::string_view ShapeDescriptorName(ShapeDescriptorKind kind) {
  switch (kind) {
    case ShapeDescriptorKind::kGood:
      return "good";
    case ShapeDescriptorKind::kEsf:
      return "esf";
    case ShapeDescriptorKind::kVfh:
      return "vfh";
  }
  return "?";
}

absl::StatusOr<ShapeDescriptorKind> ParseShapeDescriptor(
    std::string_view name) {
  for (ShapeDescriptorKind kind :
       {ShapeDescriptorKind::kGood, ShapeDescriptorKind::kEsf,
        ShapeDescriptorKind::kVfh}) {
    if (ShapeDescriptorName(kind) == name) return kind;
  }
  return absl::InvalidArgumentError(
      absl::StrCat("descriptor '", std::string(name),
                   "' is unknown; expected good, esf or vfh"));
}

absl::Status ValidateShapeDescriptorOptions(
    const ShapeDescriptorOptions& options) {
  switch (options.kind) {
    case ShapeDescriptorKind::kGood:
      return ValidateGoodOptions(options.good);
    case ShapeDescriptorKind::kEsf:
      return absl::OkStatus();
    case ShapeDescriptorKind::kVfh:
      if (!(options.vfh_normal_radius > 0) ||
          !std::isfinite(options.vfh_normal_radius)) {
        return absl::InvalidArgumentError(
            absl::StrCat("vfh_normal_radius is ", options.vfh_normal_radius,
                         "; it must be a finite value > 0 (metres)"));
      }
      return absl::OkStatus();
  }
  return absl::InvalidArgumentError("descriptor kind is unknown");
}

int ShapeDescriptorSize(const ShapeDescriptorOptions& options) {
  switch (options.kind) {
    case ShapeDescriptorKind::kGood:
      return 3 * options.good.bins * options.good.bins;
    case ShapeDescriptorKind::kEsf:
      return kEsfSize;
    case ShapeDescriptorKind::kVfh:
      return kVfhSize;
  }
  return 0;
}

absl::StatusOr<std::vector<float>> ComputeShapeDescriptor(
    const PointCloud& cloud, const ShapeDescriptorOptions& options,
    const PrincipalAxes* good_frame) {
  if (absl::Status valid = ValidateShapeDescriptorOptions(options);
      !valid.ok()) {
    return valid;
  }
  switch (options.kind) {
    case ShapeDescriptorKind::kGood: {
      absl::StatusOr<GoodDescriptor> good =
          good_frame == nullptr
              ? ComputeGoodDescriptor(cloud, options.good)
              : ComputeGoodDescriptor(cloud, *good_frame, options.good);
      if (!good.ok()) return good.status();
      return std::move(good->histogram);
    }
    case ShapeDescriptorKind::kEsf:
      return ComputeEsfDescriptor(cloud);
    case ShapeDescriptorKind::kVfh:
      return ComputeVfhDescriptor(cloud, options.vfh_normal_radius);
  }
  return absl::InvalidArgumentError("descriptor kind is unknown");
}

}  // namespace objmem
