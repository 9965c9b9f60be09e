#ifndef OBJMEM_RECOGNITION_RECOGNITION_OPTIONS_H_
#define OBJMEM_RECOGNITION_RECOGNITION_OPTIONS_H_

// The recognition room: the science of the paper (GOOD, ESF and VFH, colour
// constancy and the colour models beyond it, the 14 distance functions, the
// weighted distance and the options that make a system configuration). It may
// use the cloud room and, privately, PCL and Eigen; it knows nothing of
// memories, storage or gRPC.

#include <optional>
#include <string>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "recognition/color_descriptor.h"
#include "recognition/distance_function.h"
#include "recognition/shape_descriptor.h"

namespace objmem {

// A system configuration in the paper's sense: how a view is described and
// how two descriptions are compared. One perceptual memory has exactly one.
struct RecognitionOptions {
  ShapeDescriptorOptions shape;
  // The colour descriptor beside the shape; space kNone = shape only.
  ColorOptions color;
  // w of D(p, q) = (1 − w)·d_shape + w·d_colour, in [0, 1]. w > 0 needs a
  // colour space.
  float color_weight = 0.0f;
  // d_shape, and d_colour except for the HSV equation (ColorDissimilarity).
  DistanceFunction distance = DistanceFunction::kManhattan;
  // When set, a view whose nearest instance is farther than this is
  // "unknown". Must be finite and >= 0.
  std::optional<float> unknown_threshold;
};

// The configuration a new memory gets when none is given: GOOD with 15 bins
// and per-axis sign disambiguation, a joint HSV colour histogram of 8 bins
// per channel with weight 0.9, Manhattan distance. Chosen from the
// evaluations (docs/RESULTS.md, "Beyond the paper"): on the restaurant set
// it is among the best offline (0.981, against 0.956 for the paper's HSV
// colour constancy) and open-ended (every category learned in every run for
// 0.3 <= w <= 0.9, a quarter fewer questions and instances per category),
// and its exact search over 100,000 instances stays within 4 ms. The
// paper's configuration is one flag away: --color-model per_point.
RecognitionOptions ServiceDefaultRecognitionOptions();

// InvalidArgument naming the field and its limit.
absl::Status ValidateRecognitionOptions(const RecognitionOptions& options);

// A one-line, stable description ("descriptor=good bins=15 ..."), used in
// logs and to detect that a stored memory was built with other options.
std::string DescribeRecognitionOptions(const RecognitionOptions& options);

// The inverse of DescribeRecognitionOptions; keys it does not write keep
// their defaults. InvalidArgument naming the token that is malformed.
absl::StatusOr<RecognitionOptions> ParseRecognitionOptions(
    std::string_view description);

}  // namespace objmem

#endif  // OBJMEM_RECOGNITION_RECOGNITION_OPTIONS_H_
