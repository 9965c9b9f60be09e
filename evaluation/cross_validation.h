#ifndef OBJMEM_EVALUATION_CROSS_VALIDATION_H_
#define OBJMEM_EVALUATION_CROSS_VALIDATION_H_

#include <cstdint>
#include <vector>

#include "absl/status/statusor.h"
#include "recognition/object_view.h"
#include "recognition/recognition_options.h"

namespace objmem {

// Stratified k-fold assignment: each category's views, shuffled with
// `seed`, are dealt round-robin to the folds, so every fold holds every
// category in proportion. Returns the fold (0..k-1) of each view.
// InvalidArgument unless 2 <= k <= the number of views.
absl::StatusOr<std::vector<int>> StratifiedFolds(const std::vector<int>& labels,
                                                 int folds, uint64_t seed);

struct CrossValidationResult {
  double accuracy = 0;                // correct / all test views
  std::vector<double> fold_accuracy;  // per fold
};

// The offline evaluation of the paper: for each fold, a 1-NN instance-based
// learner trained on the other folds classifies the fold's views under the
// weighted distance of `options`, on all cores (WorkerPool::Shared). With
// `queries`, view v is classified by queries[v] instead (the same view seen
// otherwise, e.g. under changed light; EvaluateLighting).
absl::StatusOr<CrossValidationResult> CrossValidate(
    const std::vector<ObjectView>& views, const std::vector<int>& labels,
    const std::vector<int>& folds, const RecognitionOptions& options,
    const std::vector<ObjectView>* queries = nullptr);

}  // namespace objmem

#endif  // OBJMEM_EVALUATION_CROSS_VALIDATION_H_
