// The open-ended protocol on synthetic datasets whose outcome is known by
// construction.
#include "evaluation/simulated_teacher.h"

#include <gtest/gtest.h>

#include "absl/strings/str_cat.h"
#include "evaluation/perceptual_memory_agent.h"

namespace objmem {
namespace {

RecognitionOptions TinyOptions() {
  RecognitionOptions options;
  options.shape.good.bins = 2;  // 12 values per view
  return options;
}

// `views_per_category[c]` views of category c. Separable: category c's views
// sit at c along one axis, with a small spread; otherwise every view of
// every category is the same point.
struct Synthetic {
  TeachingDataset dataset;
  std::vector<ObjectView> views;
};

Synthetic MakeDataset(const std::vector<int>& views_per_category,
                      bool separable) {
  Synthetic s;
  for (size_t c = 0; c < views_per_category.size(); ++c) {
    s.dataset.categories.push_back(absl::StrCat("category", c));
    for (int v = 0; v < views_per_category[c]; ++v) {
      ObjectView view;
      view.shape.assign(12, 0.0f);
      if (separable) {
        view.shape[0] = 10.0f * static_cast<float>(c);
        view.shape[1] = 0.01f * static_cast<float>(v);
      }
      s.views.push_back(view);
      s.dataset.category_of_view.push_back(static_cast<int>(c));
    }
  }
  return s;
}

TEST(SimulatedTeacherTest, SeparableCategoriesAreAllLearned) {
  const Synthetic s = MakeDataset({20, 20, 20, 20, 20}, /*separable=*/true);
  PerceptualMemoryAgent agent(TinyOptions(), s.views);
  absl::StatusOr<Experiment> e = RunSimulatedTeacher(s.dataset, {}, 7, agent);
  ASSERT_TRUE(e.ok()) << e.status();
  EXPECT_EQ(e->nlc, 5);
  EXPECT_EQ(e->stop, StopReason::kLackOfData);
  EXPECT_DOUBLE_EQ(e->gca, 1.0);
  EXPECT_DOUBLE_EQ(e->apa, 1.0);
  // Every answer is right, so each stage ends after exactly n questions:
  // QCI = 1 + 2 + 3 + 4 + 5.
  EXPECT_EQ(e->qci, 15);
  EXPECT_DOUBLE_EQ(e->aic, 3.0);  // only the three introduction views
  ASSERT_EQ(e->categories.size(), 5u);
  int asks = 0;
  for (const CategoryRecord& c : e->categories) asks += c.asks;
  EXPECT_EQ(asks, 15);
}

TEST(SimulatedTeacherTest, IndistinguishableCategoriesReachTheBreakpoint) {
  const Synthetic s = MakeDataset({80, 80}, /*separable=*/false);
  PerceptualMemoryAgent agent(TinyOptions(), s.views);
  ProtocolOptions options;
  absl::StatusOr<Experiment> e =
      RunSimulatedTeacher(s.dataset, options, 3, agent);
  ASSERT_TRUE(e.ok()) << e.status();
  EXPECT_EQ(e->stop, StopReason::kBreakpoint);
  EXPECT_EQ(e->nlc, 2);
  // One question with one category, then 3n + B = 106 without reaching 0.8.
  EXPECT_EQ(e->qci, 1 + 3 * 2 + options.breakpoint);
  // Every view sits at distance 0 from the first stored one, so every
  // question about the second category is wrong and corrected.
  EXPECT_EQ(e->categories[1].correct, 0);
  EXPECT_EQ(e->categories[1].stored, 3 + e->categories[1].asks);
  EXPECT_DOUBLE_EQ(e->apa, 1.0);  // only the first introduction counted
}

TEST(SimulatedTeacherTest, ACategoryOutOfViewsStopsForLackOfData) {
  // Category order depends on the seed; find one where the 3-view category
  // comes second, so it is exhausted by its introduction.
  const Synthetic s = MakeDataset({10, 3}, /*separable=*/true);
  bool checked = false;
  for (uint64_t seed = 0; seed < 20 && !checked; ++seed) {
    PerceptualMemoryAgent agent(TinyOptions(), s.views);
    absl::StatusOr<Experiment> e =
        RunSimulatedTeacher(s.dataset, {}, seed, agent);
    ASSERT_TRUE(e.ok());
    if (e->categories[0].name != "category0") continue;
    checked = true;
    EXPECT_EQ(e->stop, StopReason::kLackOfData);
    EXPECT_EQ(e->nlc, 2);
    EXPECT_EQ(e->qci, 1);  // the next question is about the exhausted one
    EXPECT_EQ(e->categories[1].stored, 3);
  }
  EXPECT_TRUE(checked);
}

// An agent whose answers follow a script, to pin down the window.
class ScriptedAgent final : public TeachingAgent {
 public:
  ScriptedAgent(const TeachingDataset& dataset, std::vector<bool> script)
      : dataset_(dataset), script_(std::move(script)) {}
  absl::Status Reset() override { return absl::OkStatus(); }
  absl::Status Teach(const std::string&, size_t) override {
    return absl::OkStatus();
  }
  absl::StatusOr<std::string> Ask(size_t view) override {
    const bool right = asked_ < script_.size() ? script_[asked_] : true;
    ++asked_;
    return right ? dataset_.categories[dataset_.category_of_view[view]]
                 : "wrong";
  }
  absl::Status Correct(const std::string&, size_t) override {
    ++corrections;
    return absl::OkStatus();
  }
  int corrections = 0;

 private:
  const TeachingDataset& dataset_;
  std::vector<bool> script_;
  size_t asked_ = 0;
};

TEST(SimulatedTeacherTest, TheWindowIsExactlyThreeN) {
  const Synthetic s = MakeDataset({30, 30}, /*separable=*/true);
  // Right (introduces the second category), then with n = 2: wrong, wrong,
  // then right. After 6 questions the window [F F T T T T] gives 0.67; the
  // 7th gives [F T T T T T] = 0.83 >= 0.8 and the run ends (all learned).
  // A window of 3n - 1 (the authors' code) would end one question earlier.
  ScriptedAgent agent(s.dataset,
                      {true, false, false, true, true, true, true, true});
  absl::StatusOr<Experiment> e = RunSimulatedTeacher(s.dataset, {}, 1, agent);
  ASSERT_TRUE(e.ok());
  EXPECT_EQ(e->qci, 1 + 7);
  EXPECT_EQ(e->stop, StopReason::kLackOfData);
  EXPECT_NEAR(e->protocol_accuracy[6], 4.0 / 6, 1e-6);
  EXPECT_NEAR(e->protocol_accuracy.back(), 5.0 / 6, 1e-6);
  // APA: the accuracies at the two introductions (1 and 5/6).
  EXPECT_NEAR(e->apa, (1.0 + 5.0 / 6) / 2, 1e-6);
  EXPECT_NEAR(e->gca, 6.0 / 8, 1e-9);
  EXPECT_EQ(agent.corrections, 2);
  // GCA when 1 and when 2 categories were learned.
  ASSERT_EQ(e->gca_by_categories.size(), 2u);
  EXPECT_DOUBLE_EQ(e->gca_by_categories[0], 1.0);
  EXPECT_DOUBLE_EQ(e->gca_by_categories[1], 6.0 / 8);
}

TEST(SimulatedTeacherTest, TheSameSeedGivesTheSameExperiment) {
  const Synthetic s = MakeDataset({15, 15, 15, 15}, /*separable=*/false);
  PerceptualMemoryAgent agent(TinyOptions(), s.views);
  absl::StatusOr<Experiment> a = RunSimulatedTeacher(s.dataset, {}, 42, agent);
  absl::StatusOr<Experiment> b = RunSimulatedTeacher(s.dataset, {}, 42, agent);
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_EQ(a->qci, b->qci);
  EXPECT_EQ(a->protocol_accuracy, b->protocol_accuracy);
  ASSERT_EQ(a->categories.size(), b->categories.size());
  for (size_t i = 0; i < a->categories.size(); ++i) {
    EXPECT_EQ(a->categories[i].name, b->categories[i].name);
  }
  // Another seed introduces the categories in another order.
  bool differs = false;
  for (uint64_t seed = 43; seed < 60 && !differs; ++seed) {
    absl::StatusOr<Experiment> c =
        RunSimulatedTeacher(s.dataset, {}, seed, agent);
    differs = c->categories[0].name != a->categories[0].name;
  }
  EXPECT_TRUE(differs);
}

TEST(SimulatedTeacherTest, BadOptionsAreRejected) {
  const Synthetic s = MakeDataset({5}, true);
  PerceptualMemoryAgent agent(TinyOptions(), s.views);
  ProtocolOptions options;
  options.threshold = 1.5f;
  EXPECT_EQ(RunSimulatedTeacher(s.dataset, options, 1, agent).status().code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_FALSE(RunSimulatedTeacher(TeachingDataset{}, {}, 1, agent).ok());
}

}  // namespace
}  // namespace objmem
