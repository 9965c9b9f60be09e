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

absl::StatusOr<EvaluationDataset> LoadEvaluationDataset(const std::string& dir);

}  // namespace objmem

#endif  // OBJMEM_EVALUATION_EVALUATION_DATASET_H_
