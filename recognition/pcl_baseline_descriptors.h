#ifndef OBJMEM_RECOGNITION_PCL_BASELINE_DESCRIPTORS_H_
#define OBJMEM_RECOGNITION_PCL_BASELINE_DESCRIPTORS_H_

#include <vector>

#include "absl/status/statusor.h"
#include "cloud/point_cloud.h"

namespace objmem {

inline constexpr int kEsfSize = 640;
inline constexpr int kVfhSize = 308;

// Ensemble of Shape Functions (W. Wohlkinger, M. Vincze, "Ensemble of shape
// functions for 3D object classification", ROBIO 2011) through
// pcl::ESFEstimation: 640 values. The cloud must come from PrepareCloud.
absl::StatusOr<std::vector<float>> ComputeEsfDescriptor(
    const PointCloud& cloud);

// Viewpoint Feature Histogram (R. B. Rusu et al., "Fast 3D recognition and
// pose using the Viewpoint Feature Histogram", IROS 2010) through
// pcl::VFHEstimation: 308 values. Normals are estimated with
// pcl::NormalEstimation over a k-d tree within `normal_radius` metres
// (> 0; the paper's best value is 0.06). The cloud must come from
// PrepareCloud.
absl::StatusOr<std::vector<float>> ComputeVfhDescriptor(const PointCloud& cloud,
                                                        double normal_radius);

}  // namespace objmem

#endif  // OBJMEM_RECOGNITION_PCL_BASELINE_DESCRIPTORS_H_
