#ifndef OBJMEM_CLIENT_EVALUATION_DATASET_H_
#define OBJMEM_CLIENT_EVALUATION_DATASET_H_

#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "recognition/point_cloud.h"
#include "recognition/simulated_teacher.h"

namespace objmem::cli {

// A dataset folder (one subfolder per category, .pcd/.ply views) loaded and
// prepared once for an evaluation, in sorted order.
struct EvaluationDataset {
  TeachingDataset teaching;  // category names and each view's category
  std::vector<std::string> files;
  std::vector<PointCloud> clouds;
};

absl::StatusOr<EvaluationDataset> LoadEvaluationDataset(const std::string& dir);

// A sweep value list: "0:1:0.1" (inclusive), "0.2,0.5" or "0.9".
// InvalidArgument naming `flag`.
absl::StatusOr<std::vector<double>> ParseValueList(const std::string& text,
                                                   const std::string& flag);

// Runs client/python/plot_results.py (Debian's python3 with matplotlib)
// with `arguments`, writing the figures into `dir`. Returns its exit code.
int RunPlotScript(const std::string& arguments, const std::string& dir);

}  // namespace objmem::cli

#endif  // OBJMEM_CLIENT_EVALUATION_DATASET_H_
