#include "recognition/weighted_distance.h"

#include "recognition/distance_function.h"

namespace objmem {

float WeightedDistance(std::span<const float> shape_p,
                       std::span<const float> color_p,
                       std::span<const float> shape_q,
                       std::span<const float> color_q,
                       const RecognitionOptions& options) {
  const float w = options.color_weight;
  float d = 0;
  if (w < 1) d += (1 - w) * Distance(options.distance, shape_p, shape_q);
  if (w > 0) {
    d += w *
         ColorDissimilarity(color_p, color_q, options.color, options.distance);
  }
  return d;
}

}  // namespace objmem
