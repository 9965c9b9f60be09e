#include "evaluation/cross_validation.h"

#include <gtest/gtest.h>

#include <map>
#include <random>

namespace objmem {
namespace {

TEST(CrossValidationTest, FoldsAreStratifiedAndSeeded) {
  std::vector<int> labels;
  for (int c = 0; c < 4; ++c) {
    for (int i = 0; i < 30; ++i) labels.push_back(c);
  }
  absl::StatusOr<std::vector<int>> folds = StratifiedFolds(labels, 10, 7);
  ASSERT_TRUE(folds.ok());
  std::map<std::pair<int, int>, int> per_fold_category;
  for (size_t v = 0; v < labels.size(); ++v)
    ++per_fold_category[{(*folds)[v], labels[v]}];
  for (int f = 0; f < 10; ++f) {
    for (int c = 0; c < 4; ++c)
      EXPECT_EQ((per_fold_category[{f, c}]), 3) << f << "," << c;
  }
  EXPECT_EQ(*StratifiedFolds(labels, 10, 7), *folds);
  EXPECT_NE(*StratifiedFolds(labels, 10, 8), *folds);
  EXPECT_FALSE(StratifiedFolds(labels, 1, 7).ok());
  EXPECT_FALSE(StratifiedFolds(labels, 121, 7).ok());
}

TEST(CrossValidationTest, AccuracyOfSeparableAndOfMixedData) {
  RecognitionOptions options;
  options.shape.good.bins = 2;
  std::mt19937 rng(1);
  std::normal_distribution<float> noise(0.0f, 0.01f);
  std::vector<ObjectView> views;
  std::vector<int> labels;
  for (int c = 0; c < 3; ++c) {
    for (int i = 0; i < 20; ++i) {
      ObjectView view;
      view.shape.assign(12, 0.0f);
      view.shape[c] = 1.0f + noise(rng);
      views.push_back(view);
      labels.push_back(c);
    }
  }
  const std::vector<int> folds = *StratifiedFolds(labels, 5, 3);
  absl::StatusOr<CrossValidationResult> separable =
      CrossValidate(views, labels, folds, options);
  ASSERT_TRUE(separable.ok());
  EXPECT_DOUBLE_EQ(separable->accuracy, 1.0);
  EXPECT_EQ(separable->fold_accuracy.size(), 5u);
  // Labels that ignore the data: 1-NN can do no better than chance-ish.
  std::vector<int> shuffled = labels;
  std::shuffle(shuffled.begin(), shuffled.end(), rng);
  absl::StatusOr<CrossValidationResult> mixed =
      CrossValidate(views, shuffled, *StratifiedFolds(shuffled, 5, 3), options);
  ASSERT_TRUE(mixed.ok());
  EXPECT_LT(mixed->accuracy, 0.7);
}

}  // namespace
}  // namespace objmem
