#ifndef OBJMEM_RECOGNITION_COLOR_CONSTANCY_H_
#define OBJMEM_RECOGNITION_COLOR_CONSTANCY_H_

#include <array>
#include <span>
#include <string_view>

#include "absl/status/statusor.h"
#include "cloud/point_cloud.h"
#include "recognition/distance_function.h"

namespace objmem {

// The colour spaces of the paper; kNone means shape only.
enum class ColorSpace { kNone, kRgb, kYuv, kHsv };

std::string_view ColorSpaceName(ColorSpace space);
absl::StatusOr<ColorSpace> ParseColorSpace(std::string_view name);

// The colour constancy of a view (its average colour), three values whose
// meaning depends on the space:
//  - kRgb: mean R, G, B, each / 255, in [0, 1].
//  - kYuv: the paper's matrix applied to the mean RGB, +128 on U and V, then
//          each / 255, in [0, 1].
//  - kHsv: every point converted to HSV from its normalized RGB (min/max
//          formula), then averaged: H in degrees [0, 360), S in [0, 1],
//          V in [0, 255] — the units the paper's HSV dissimilarity expects.
using Color = std::array<float, 3>;

// InvalidArgument when the space is kNone or the cloud has no colour (a
// colour space is configured but cloud.rgb is empty). The cloud must come
// from PrepareCloud.
absl::StatusOr<Color> ComputeColorConstancy(const PointCloud& cloud,
                                            ColorSpace space);

// The colour dissimilarity d_c of the paper: for kHsv its own equation,
//   min(|ΔH|, 360 − |ΔH|) / 180 + |ΔS| + |ΔV| / 255  (in [0, 3]),
// for kRgb and kYuv the given distance function on the three values.
float ColorDissimilarity(const Color& p, const Color& q, ColorSpace space,
                         DistanceFunction function);

// out[i] = ColorDissimilarity(p, qs[i], space, function) for every i, with
// the same results; the HSV loop vectorizes.
void ColorDissimilarities(const Color& p, std::span<const Color> qs,
                          ColorSpace space, DistanceFunction function,
                          float* out);

}  // namespace objmem

#endif  // OBJMEM_RECOGNITION_COLOR_CONSTANCY_H_
