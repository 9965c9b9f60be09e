#include "evaluation/cross_validation.h"

#include <algorithm>
#include <limits>
#include <random>

#include "absl/strings/str_cat.h"
#include "memory/worker_pool.h"
#include "recognition/weighted_distance.h"

namespace objmem {

absl::StatusOr<std::vector<int>> StratifiedFolds(const std::vector<int>& labels,
                                                 int folds, uint64_t seed) {
  if (folds < 2 || static_cast<size_t>(folds) > labels.size()) {
    return absl::InvalidArgumentError(absl::StrCat(
        "folds is ", folds, "; it must be in [2, ", labels.size(), "]"));
  }
  const int categories =
      labels.empty() ? 0 : *std::max_element(labels.begin(), labels.end()) + 1;
  std::vector<std::vector<size_t>> members(categories);
  for (size_t v = 0; v < labels.size(); ++v) members[labels[v]].push_back(v);
  std::mt19937_64 rng(seed);
  std::vector<int> fold_of(labels.size(), 0);
  int next = 0;  // continue the deal across categories so folds stay even
  for (std::vector<size_t>& list : members) {
    std::shuffle(list.begin(), list.end(), rng);
    for (size_t v : list) fold_of[v] = next++ % folds;
  }
  return fold_of;
}

absl::StatusOr<CrossValidationResult> CrossValidate(
    const std::vector<ObjectView>& views, const std::vector<int>& labels,
    const std::vector<int>& folds, const RecognitionOptions& options,
    const std::vector<ObjectView>* queries) {
  if (views.size() != labels.size() || views.size() != folds.size() ||
      (queries != nullptr && queries->size() != views.size())) {
    return absl::InvalidArgumentError(
        "views, labels, folds and queries differ in size");
  }
  const std::vector<ObjectView>& asked = queries ? *queries : views;
  if (absl::Status valid = ValidateRecognitionOptions(options); !valid.ok()) {
    return valid;
  }
  const int fold_count =
      folds.empty() ? 0 : *std::max_element(folds.begin(), folds.end()) + 1;
  std::vector<int> correct(views.size(), 0);
  WorkerPool::Shared().ParallelFor(views.size(), [&](size_t q) {
    float best = std::numeric_limits<float>::infinity();
    int answer = -1;
    for (size_t r = 0; r < views.size(); ++r) {
      if (folds[r] == folds[q]) continue;  // train on the other folds
      const float d = WeightedDistance(asked[q].shape, asked[q].color,
                                       views[r].shape, views[r].color, options);
      if (d < best) best = d, answer = labels[r];
    }
    correct[q] = answer == labels[q];
  });
  CrossValidationResult result;
  std::vector<int> fold_correct(fold_count, 0), fold_size(fold_count, 0);
  int total = 0;
  for (size_t v = 0; v < views.size(); ++v) {
    fold_correct[folds[v]] += correct[v];
    ++fold_size[folds[v]];
    total += correct[v];
  }
  for (int f = 0; f < fold_count; ++f) {
    result.fold_accuracy.push_back(
        fold_size[f] ? static_cast<double>(fold_correct[f]) / fold_size[f] : 0);
  }
  result.accuracy =
      views.empty() ? 0 : static_cast<double>(total) / views.size();
  return result;
}

}  // namespace objmem
