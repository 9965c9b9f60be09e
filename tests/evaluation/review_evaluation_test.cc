// The simulated reviewers on a synthetic dataset whose mistakes lie where
// categories overlap: the paper's teacher answers exactly the mistakes and
// learns every category; the queue's answers find more mistakes than
// random ones; bad options are refused by name.
#include "evaluation/review_evaluation.h"

#include <gtest/gtest.h>

#include "absl/strings/str_cat.h"

namespace objmem {
namespace {

// Four categories on a line, 40 views each: category c's at c + u, u in
// [0, 1.3), so neighbours overlap by 0.3 and answers there are doubtful.
struct Line {
  TeachingDataset dataset;
  std::vector<ObjectView> views;
};

Line MakeLine() {
  Line line;
  for (int c = 0; c < 4; ++c) {
    line.dataset.categories.push_back(absl::StrCat("category", c));
    for (int v = 0; v < 40; ++v) {
      ObjectView view;
      view.shape.assign(12, 0.0f);  // TinyOptions' GOOD-2 size
      view.shape[0] = static_cast<float>(c) + 1.3f * static_cast<float>(v) / 40;
      line.views.push_back(view);
      line.dataset.category_of_view.push_back(c);
    }
  }
  return line;
}

RecognitionOptions TinyOptions() {
  RecognitionOptions options;
  options.shape.good.bins = 2;
  return options;
}

ReviewExperimentOptions Small() {
  ReviewExperimentOptions options;
  options.initial_categories = 2;
  options.round_size = 20;
  options.answers_per_round = 3;
  return options;
}

TEST(ReviewEvaluationTest, TheTeacherAnswersEveryMistakeAndLearnsAll) {
  const Line line = MakeLine();
  for (uint64_t seed = 1; seed <= 5; ++seed) {
    absl::StatusOr<ReviewExperiment> e =
        RunReviewExperiment(line.dataset, line.views, TinyOptions(), Small(),
                            Reviewer::kTeacher, seed);
    ASSERT_TRUE(e.ok()) << e.status();
    EXPECT_EQ(e->initial_categories, 2);
    // 128 views in the stream (160 less 32 held out) in rounds of 20.
    ASSERT_EQ(e->rounds.size(), 7u);
    const ReviewRound& last = e->rounds.back();
    EXPECT_EQ(last.corrections, last.answers);
    EXPECT_GT(last.answers, 0);
    EXPECT_EQ(last.categories, 4);
    EXPECT_GT(last.accuracy, e->initial_accuracy);
    for (size_t r = 1; r < e->rounds.size(); ++r) {
      EXPECT_GE(e->rounds[r].answers, e->rounds[r - 1].answers);
    }
  }
}

TEST(ReviewEvaluationTest, TheQueueFindsMoreMistakesThanChance) {
  const Line line = MakeLine();
  int queue_wrong = 0, random_wrong = 0, queue_answers = 0, random_answers = 0;
  for (uint64_t seed = 1; seed <= 10; ++seed) {
    for (Reviewer reviewer : {Reviewer::kQueue, Reviewer::kRandom}) {
      absl::StatusOr<ReviewExperiment> e = RunReviewExperiment(
          line.dataset, line.views, TinyOptions(), Small(), reviewer, seed);
      ASSERT_TRUE(e.ok()) << e.status();
      const ReviewRound& last = e->rounds.back();
      // K per round at most (the queue's may be fewer: one per key).
      EXPECT_LE(last.answers, 3 * static_cast<int>(e->rounds.size()));
      (reviewer == Reviewer::kQueue ? queue_wrong : random_wrong) +=
          last.corrections;
      (reviewer == Reviewer::kQueue ? queue_answers : random_answers) +=
          last.answers;
      for (const auto& [usefulness, wrong] : e->doubts) {
        EXPECT_GE(usefulness, 0.0);
        EXPECT_LE(usefulness, 1.0);
      }
    }
  }
  ASSERT_GT(queue_answers, 0);
  ASSERT_GT(random_answers, 0);
  EXPECT_GT(static_cast<double>(queue_wrong) / queue_answers,
            static_cast<double>(random_wrong) / random_answers);
}

TEST(ReviewEvaluationTest, OptionsOutOfRangeAreRefusedByName) {
  const Line line = MakeLine();
  const auto refused = [&](ReviewExperimentOptions options,
                           const std::string& name) {
    absl::StatusOr<ReviewExperiment> e = RunReviewExperiment(
        line.dataset, line.views, TinyOptions(), options, Reviewer::kQueue, 1);
    EXPECT_EQ(e.status().code(), absl::StatusCode::kInvalidArgument) << name;
    EXPECT_NE(e.status().message().find(name), std::string::npos) << e.status();
  };
  ReviewExperimentOptions options = Small();
  options.round_size = 0;
  refused(options, "round_size");
  options = Small();
  options.answers_per_round = 0;
  refused(options, "answers_per_round");
  options = Small();
  options.test_fraction = 1.0;
  refused(options, "test_fraction");
  options = Small();
  options.initial_categories = 5;
  refused(options, "initial_categories");
  options = Small();
  options.initial_views = 0;
  refused(options, "initial_views");
}

}  // namespace
}  // namespace objmem
