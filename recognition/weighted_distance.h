#ifndef OBJMEM_RECOGNITION_WEIGHTED_DISTANCE_H_
#define OBJMEM_RECOGNITION_WEIGHTED_DISTANCE_H_

#include <span>

#include "recognition/color_descriptor.h"
#include "recognition/recognition_options.h"

namespace objmem {

// The paper's weighted shape + colour distance (its equation for D):
//   D(p, q) = (1 − w)·d_shape(p, q) + w·d_colour(p, q).
// A term whose weight is 0 is not computed, so w = 1 ignores the shape even
// where d_shape would be infinite. `options` must be valid
// (ValidateRecognitionOptions); shapes, and colours, must have equal sizes.
float WeightedDistance(std::span<const float> shape_p,
                       std::span<const float> color_p,
                       std::span<const float> shape_q,
                       std::span<const float> color_q,
                       const RecognitionOptions& options);

}  // namespace objmem

#endif  // OBJMEM_RECOGNITION_WEIGHTED_DISTANCE_H_
