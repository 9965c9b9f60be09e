#ifndef OBJMEM_RECOGNITION_CLOUD_VALIDATION_H_
#define OBJMEM_RECOGNITION_CLOUD_VALIDATION_H_

#include <cstddef>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "cloud/point_cloud.h"

namespace objmem {

// The fewest finite points a view may have: below this the principal axes
// (and every descriptor built on them) are meaningless.
inline constexpr size_t kMinPoints = 10;

// Validates a cloud and applies the non-finite policy: points with a NaN or
// infinite coordinate are dropped (a depth sensor reports missing depth that
// way), together with their colour. Returns InvalidArgument, naming the field
// and the limit, when
//  - xyz is not a multiple of 3,
//  - rgb is neither empty nor exactly 3 values per point,
//  - fewer than kMinPoints finite points remain.
// A cloud with no invalid point is returned unchanged (moved, not copied).
absl::StatusOr<PointCloud> PrepareCloud(PointCloud cloud);

// Returns InvalidArgument when the two largest eigenvalues of the cloud's
// covariance leave no reference frame: all points identical, or all points on
// one line. Planar clouds are fine (their smallest eigenvalue is 0).
absl::Status CheckReferenceFrameSpread(float middle, float largest);

// The same check for callers that have not computed the covariance.
absl::Status CheckReferenceFrameSpread(const PointCloud& cloud);

}  // namespace objmem

#endif  // OBJMEM_RECOGNITION_CLOUD_VALIDATION_H_
