#ifndef OBJMEM_EVALUATION_EVALUATION_DATASET_H_
#define OBJMEM_EVALUATION_EVALUATION_DATASET_H_

#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "cloud/point_cloud.h"
#include "evaluation/simulated_teacher.h"

namespace objmem {

// A dataset folder (one subfolder per category, .pcd/.ply views) loaded and
// prepared once for an evaluation, in sorted order.
struct EvaluationDataset {
  TeachingDataset teaching;  // category names and each view's category
  std::vector<std::string> files;
  std::vector<PointCloud> clouds;
};

// With camera_noise > 0, every view is seen through one noisy camera,
// taught and tested alike, as tests/benchmarks/noisy_dataset.py writes a
// copy: Gaussian noise of standard deviation camera_noise (of 255) added to
// each R, G and B, rounded and clamped (ApplyLightChange's kNoise), seeded
// by the view's file name, so that one dataset and noise give one result;
// shapes are untouched. InvalidArgument naming camera_noise unless it is
// in [0, 255].
absl::StatusOr<EvaluationDataset> LoadEvaluationDataset(
    const std::string& dir, double camera_noise = 0);

}  // namespace objmem

#endif  // OBJMEM_EVALUATION_EVALUATION_DATASET_H_
