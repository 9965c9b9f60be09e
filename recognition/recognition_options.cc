#include "recognition/recognition_options.h"

#include <cmath>

#include "absl/strings/str_cat.h"

namespace objmem {

absl::Status ValidateRecognitionOptions(const RecognitionOptions& options) {
  if (absl::Status shape = ValidateShapeDescriptorOptions(options.shape);
      !shape.ok()) {
    return shape;
  }
  if (!(options.color_weight >= 0 && options.color_weight <= 1)) {
    return absl::InvalidArgumentError(absl::StrCat(
        "color_weight is ", options.color_weight, "; it must be in [0, 1]"));
  }
  if (options.color_weight > 0 && options.color_space == ColorSpace::kNone) {
    return absl::InvalidArgumentError(
        absl::StrCat("color_weight is ", options.color_weight,
                     " but color_space is none; choose rgb, yuv or hsv"));
  }
  if (options.unknown_threshold &&
      !(*options.unknown_threshold >= 0 &&
        std::isfinite(*options.unknown_threshold))) {
    return absl::InvalidArgumentError(
        absl::StrCat("unknown_threshold is ", *options.unknown_threshold,
                     "; it must be a finite value >= 0"));
  }
  return absl::OkStatus();
}

std::string DescribeRecognitionOptions(const RecognitionOptions& options) {
  std::string out = absl::StrCat(
      "descriptor=", std::string(ShapeDescriptorName(options.shape.kind)));
  switch (options.shape.kind) {
    case ShapeDescriptorKind::kGood:
      absl::StrAppend(&out, " bins=", options.shape.good.bins, " sign_mode=",
                      std::string(SignModeName(options.shape.good.sign_mode)),
                      " sign_threshold=", options.shape.good.sign_threshold,
                      " padding=", options.shape.good.padding);
      break;
    case ShapeDescriptorKind::kEsf:
      break;
    case ShapeDescriptorKind::kVfh:
      absl::StrAppend(&out, " normal_radius=", options.shape.vfh_normal_radius);
      break;
  }
  absl::StrAppend(
      &out, " color_space=", std::string(ColorSpaceName(options.color_space)),
      " color_weight=", options.color_weight,
      " distance=", std::string(DistanceFunctionName(options.distance)));
  if (options.unknown_threshold) {
    absl::StrAppend(&out, " unknown_threshold=", *options.unknown_threshold);
  }
  return out;
}

}  // namespace objmem
