#ifndef OBJMEM_EVALUATION_FOLD_MEMORIES_H_
#define OBJMEM_EVALUATION_FOLD_MEMORIES_H_

#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include "absl/status/statusor.h"
#include "evaluation/evaluation_dataset.h"
#include "memory/perceptual_memory.h"
#include "recognition/object_view.h"
#include "recognition/recognition_options.h"

namespace objmem {

// What the k-fold evaluations of frames share (EvaluateScenes,
// EvaluateTracking): every view of a dataset described once, as a memory
// instance would be, a stratified split of them into folds, and per fold a
// 1-NN memory of the other folds' views, made when first asked for.
//
// Not thread-safe; one per evaluation.
class FoldMemories {
 public:
  // The dataset's views described under `options` and split into `folds`
  // (StratifiedFolds with `seed`). The error of a view that cannot be
  // described names its file; InvalidArgument for a bad fold count.
  static absl::StatusOr<FoldMemories> Create(const EvaluationDataset& dataset,
                                             const RecognitionOptions& options,
                                             int folds, uint64_t seed);

  // Each view's fold, and its description.
  const std::vector<int>& fold_of_view() const { return folds_; }
  const std::vector<ObjectView>& views() const { return views_; }
  // The views of one fold, in the dataset's order.
  std::vector<int> ViewsOf(int fold) const;

  // The memory of every view outside `fold`; the error of its making.
  absl::StatusOr<PerceptualMemory*> MemoryWithout(int fold);

  // The memories are taught these descriptions instead of views(), one per
  // view in the dataset's order (none: the view is left out of every
  // memory), e.g. the views as a robot's camera saw them on a table. Call
  // before the first MemoryWithout.
  void TeachFrom(std::vector<std::optional<ObjectView>> taught);

 private:
  FoldMemories(const EvaluationDataset& dataset, RecognitionOptions options,
               std::vector<int> folds, std::vector<ObjectView> views);

  const EvaluationDataset* dataset_;
  RecognitionOptions options_;
  std::vector<int> folds_;
  std::vector<ObjectView> views_;
  std::vector<std::optional<ObjectView>> taught_;  // empty: views_
  std::vector<std::unique_ptr<PerceptualMemory>> memories_;
};

}  // namespace objmem

#endif  // OBJMEM_EVALUATION_FOLD_MEMORIES_H_
