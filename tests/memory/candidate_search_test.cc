#include "memory/candidate_search.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "absl/strings/str_cat.h"
#include "memory/perceptual_memory.h"
#include "recognition/weighted_distance.h"

namespace objmem {
namespace {

// Clustered GOOD-like histograms (a few prototypes plus noise, as a fleet's
// memory of few categories is), so many rows compete for the top ranks.
std::vector<float> NoisyCopy(const std::vector<float>& prototype,
                             std::mt19937& rng) {
  std::normal_distribution<float> noise(0.0f, 0.002f);
  std::vector<float> h = prototype;
  for (float& v : h) v = std::max(0.0f, v + noise(rng));
  return h;
}

std::vector<float> Prototype(std::mt19937& rng) {
  std::uniform_real_distribution<float> value(0.0f, 1.0f);
  std::vector<float> h(675);
  for (float& v : h) v = value(rng) < 0.3f ? value(rng) / 70 : 0.0f;
  return h;
}

// A memory spanning several chunks (so several threads), asked a batch of
// queries with different top_k: every answer equals brute force, in order
// and with ties broken towards the earlier row, and equals the answer to the
// same query asked alone.
TEST(CandidateSearchTest, BatchesOverChunksAreExact) {
  for (float w : {0.0f, 0.9f}) {
    RecognitionOptions options;
    options.color.space = w > 0 ? ColorSpace::kHsv : ColorSpace::kNone;
    options.color_weight = w;
    std::unique_ptr<PerceptualMemory> memory =
        *PerceptualMemory::Create(options);
    std::mt19937 rng(5);
    std::uniform_real_distribution<float> unit(0.0f, 1.0f);
    std::vector<std::vector<float>> prototypes;
    for (int p = 0; p < 12; ++p) prototypes.push_back(Prototype(rng));
    std::vector<ObjectView> stored;
    for (int i = 0; i < 13000; ++i) {
      ObjectView view{NoisyCopy(prototypes[i % 12], rng),
                      {360 * unit(rng), unit(rng), 255 * unit(rng)}};
      if (i % 1000 == 999) view = stored[i - 500];  // exact duplicates: ties
      ASSERT_TRUE(memory->Teach(absl::StrCat("c", i % 12), view, {}).ok());
      stored.push_back(std::move(view));
    }
    std::vector<ObjectView> views;
    std::vector<RecognitionQuery> queries;
    for (int q = 0; q < 40; ++q) {
      views.push_back(
          q % 4 == 0
              ? stored[q * 300 + 499]
              : ObjectView{NoisyCopy(prototypes[q % 12], rng),
                           {360 * unit(rng), unit(rng), 255 * unit(rng)}});
    }
    for (int q = 0; q < 40; ++q) queries.push_back({&views[q], 1 + q % 12});
    const auto batch = memory->RecognizeBatch(queries);
    ASSERT_EQ(batch.size(), queries.size());
    for (size_t q = 0; q < queries.size(); ++q) {
      std::vector<std::pair<float, InstanceId>> expected;
      for (size_t i = 0; i < stored.size(); ++i) {
        expected.emplace_back(
            WeightedDistance(views[q].shape, views[q].color, stored[i].shape,
                             stored[i].color, options),
            static_cast<InstanceId>(i + 1));
      }
      std::stable_sort(
          expected.begin(), expected.end(),
          [](const auto& a, const auto& b) { return a.first < b.first; });
      ASSERT_TRUE(batch[q].ok()) << batch[q].status();
      const std::vector<Neighbour>& got = batch[q]->neighbours;
      ASSERT_EQ(got.size(), static_cast<size_t>(queries[q].top_k));
      for (size_t k = 0; k < got.size(); ++k) {
        EXPECT_EQ(got[k].distance, expected[k].first)
            << "w=" << w << " query " << q << " k=" << k;
        EXPECT_EQ(got[k].id, expected[k].second)
            << "w=" << w << " query " << q << " k=" << k;
      }
      const auto alone = memory->Recognize(views[q], queries[q].top_k);
      ASSERT_TRUE(alone.ok());
      ASSERT_EQ(alone->neighbours.size(), got.size());
      for (size_t k = 0; k < got.size(); ++k) {
        EXPECT_EQ(alone->neighbours[k].id, got[k].id);
      }
    }
  }
}

// A bad query in a batch gets its own error; the others are answered.
TEST(CandidateSearchTest, BadQueriesInABatchFailAlone) {
  std::unique_ptr<PerceptualMemory> memory =
      *PerceptualMemory::Create(RecognitionOptions{});
  std::mt19937 rng(2);
  const std::vector<float> prototype = Prototype(rng);
  for (int i = 0; i < 100; ++i) {
    ASSERT_TRUE(
        memory->Teach("c", ObjectView{NoisyCopy(prototype, rng), {}}, {}).ok());
  }
  const ObjectView good{prototype, {}};
  const ObjectView short_view{std::vector<float>(10, 0.0f), {}};
  const RecognitionQuery queries[] = {
      {&good, 1}, {&short_view, 1}, {&good, 0}, {&good, 3}};
  const auto results = memory->RecognizeBatch(queries);
  ASSERT_EQ(results.size(), 4u);
  EXPECT_TRUE(results[0].ok());
  EXPECT_EQ(results[1].status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(results[1].status().message().find("view.shape has 10 values"),
            std::string::npos);
  EXPECT_EQ(results[2].status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(results[2].status().message().find("top_k is 0"),
            std::string::npos);
  ASSERT_TRUE(results[3].ok());
  EXPECT_EQ(results[3]->neighbours.size(), 3u);
  EXPECT_EQ(results[3]->neighbours[0].id, results[0]->neighbours[0].id);
}

}  // namespace
}  // namespace objmem
