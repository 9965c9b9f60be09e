#include "evaluation/fold_memories.h"

#include <utility>

#include "absl/strings/str_cat.h"
#include "evaluation/cross_validation.h"

namespace objmem {

FoldMemories::FoldMemories(const EvaluationDataset& dataset,
                           RecognitionOptions options, std::vector<int> folds,
                           std::vector<ObjectView> views)
    : dataset_(&dataset),
      options_(std::move(options)),
      folds_(std::move(folds)),
      views_(std::move(views)) {}

absl::StatusOr<FoldMemories> FoldMemories::Create(
    const EvaluationDataset& dataset, const RecognitionOptions& options,
    int folds, uint64_t seed) {
  absl::StatusOr<std::vector<int>> split =
      StratifiedFolds(dataset.teaching.category_of_view, folds, seed);
  if (!split.ok()) return split.status();
  std::vector<ObjectView> views(dataset.clouds.size());
  for (size_t v = 0; v < dataset.clouds.size(); ++v) {
    absl::StatusOr<ObjectView> view =
        DescribePreparedCloud(dataset.clouds[v], options);
    if (!view.ok()) {
      return absl::Status(
          view.status().code(),
          absl::StrCat(dataset.files[v], ": ", view.status().message()));
    }
    views[v] = *std::move(view);
  }
  FoldMemories memories(dataset, options, *std::move(split), std::move(views));
  memories.memories_.resize(folds);
  return memories;
}

void FoldMemories::TeachFrom(std::vector<std::optional<ObjectView>> taught) {
  taught_ = std::move(taught);
}

std::vector<int> FoldMemories::ViewsOf(int fold) const {
  std::vector<int> in_fold;
  for (size_t v = 0; v < folds_.size(); ++v) {
    if (folds_[v] == fold) in_fold.push_back(static_cast<int>(v));
  }
  return in_fold;
}

absl::StatusOr<PerceptualMemory*> FoldMemories::MemoryWithout(int fold) {
  if (memories_[fold]) return memories_[fold].get();
  absl::StatusOr<std::unique_ptr<PerceptualMemory>> memory =
      PerceptualMemory::Create(options_);
  if (!memory.ok()) return memory.status();
  const std::vector<int>& labels = dataset_->teaching.category_of_view;
  for (size_t v = 0; v < views_.size(); ++v) {
    if (folds_[v] == fold) continue;
    if (!taught_.empty() && !taught_[v]) continue;
    absl::StatusOr<InstanceId> taught = (*memory)->Teach(
        dataset_->teaching.categories[labels[v]],
        taught_.empty() ? views_[v] : *taught_[v], Provenance{});
    if (!taught.ok()) return taught.status();
  }
  memories_[fold] = *std::move(memory);
  return memories_[fold].get();
}

}  // namespace objmem
