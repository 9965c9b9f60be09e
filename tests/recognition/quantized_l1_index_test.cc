#include "recognition/quantized_l1_index.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "absl/strings/str_cat.h"
#include "recognition/distance_function.h"
#include "recognition/perceptual_memory.h"
#include "recognition/weighted_distance.h"

namespace objmem {
namespace {

// GOOD-like: three sparse blocks of 225 values, each summing to 1, a few
// concentrated enough to clamp at 255 codes.
std::vector<float> GoodLikeHistogram(std::mt19937& rng) {
  std::uniform_real_distribution<float> value(0.0f, 1.0f);
  std::bernoulli_distribution occupied(0.3);
  std::vector<float> h(675, 0.0f);
  for (int block = 0; block < 3; ++block) {
    float sum = 0;
    for (int i = 0; i < 225; ++i) {
      float& v = h[block * 225 + i];
      v = occupied(rng) ? value(rng) : 0.0f;
      if (i == 7 && value(rng) < 0.2f) v = 40.0f;  // a dominant bin
      sum += v;
    }
    for (int i = 0; i < 225; ++i) h[block * 225 + i] /= sum;
  }
  return h;
}

TEST(QuantizedL1IndexTest, BoundsHoldForEveryPair) {
  std::mt19937 rng(3);
  QuantizedL1Index index(675);
  std::vector<std::vector<float>> rows;
  for (int i = 0; i < 200; ++i) {
    rows.push_back(GoodLikeHistogram(rng));
    index.Append(rows.back());
  }
  std::vector<float> approximate, slack;
  for (int q = 0; q < 20; ++q) {
    const std::vector<float> query = GoodLikeHistogram(rng);
    index.Scan(index.Quantize(query), approximate, slack);
    ASSERT_EQ(approximate.size(), rows.size());
    for (size_t r = 0; r < rows.size(); ++r) {
      const float exact =
          Distance(DistanceFunction::kManhattan, query, rows[r]);
      EXPECT_LE(std::fabs(exact - approximate[r]), slack[r] * 1.001f + 1e-5f)
          << "row " << r;
    }
  }
  // Removal keeps the rows aligned with the memory's swap-with-last.
  index.RemoveRow(0);
  index.Scan(index.Quantize(rows.back()), approximate, slack);
  EXPECT_EQ(approximate[0], 0.0f);
}

// The index must change nothing: the same neighbours and distances as a
// brute-force scan with the plain distance, for Manhattan and Gower, with and
// without colour, after deletions too.
TEST(QuantizedL1IndexTest, RecognitionStaysExact) {
  for (DistanceFunction distance :
       {DistanceFunction::kManhattan, DistanceFunction::kGower}) {
    for (float w : {0.0f, 0.4f, 1.0f}) {
      RecognitionOptions options;
      options.distance = distance;
      options.color_space = w > 0 ? ColorSpace::kHsv : ColorSpace::kNone;
      options.color_weight = w;
      std::unique_ptr<PerceptualMemory> memory =
          *PerceptualMemory::Create(options);
      std::mt19937 rng(11);
      std::uniform_real_distribution<float> unit(0.0f, 1.0f);
      std::vector<Instance> stored;
      for (int i = 0; i < 600; ++i) {
        ObjectView view{GoodLikeHistogram(rng),
                        {360 * unit(rng), unit(rng), 255 * unit(rng)}};
        const InstanceId id =
            *memory->Teach(absl::StrCat("c", i % 7), view, {});
        stored.push_back({id, "", view, {}});
      }
      for (int i = 0; i < 600; i += 5) {
        ASSERT_TRUE(memory->DeleteInstance(stored[i].id).ok());
      }
      for (int q = 0; q < 25; ++q) {
        // Some queries are stored views (distance 0), most are new.
        const ObjectView query =
            q % 5 == 0
                ? stored[q * 7 + 1].view
                : ObjectView{GoodLikeHistogram(rng),
                             {360 * unit(rng), unit(rng), 255 * unit(rng)}};
        std::vector<std::pair<float, InstanceId>> expected;
        for (int i = 0; i < 600; ++i) {
          if (i % 5 == 0) continue;
          expected.emplace_back(
              WeightedDistance(query.shape, query.color, stored[i].view.shape,
                               stored[i].view.color, options),
              stored[i].id);
        }
        std::sort(expected.begin(), expected.end());
        absl::StatusOr<RecognitionResult> result = memory->Recognize(query, 10);
        ASSERT_TRUE(result.ok());
        ASSERT_EQ(result->neighbours.size(), 10u);
        for (size_t k = 0; k < 10; ++k) {
          EXPECT_EQ(result->neighbours[k].distance, expected[k].first)
              << DistanceFunctionName(distance) << " w=" << w << " k=" << k;
          if (w < 1) {  // with w = 1 random colours may tie
            EXPECT_EQ(result->neighbours[k].id, expected[k].second);
          }
        }
      }
    }
  }
}

}  // namespace
}  // namespace objmem
