#include "memory/quantized_l1_index.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>
#include <random>

#include "absl/strings/str_cat.h"
#include "memory/perceptual_memory.h"
#include "recognition/distance_function.h"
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
  QuantizedL1Index index(675, QuantizedL1Index::kGoodStep);
  std::vector<std::vector<float>> rows;
  for (int i = 0; i < 200; ++i) {
    rows.push_back(GoodLikeHistogram(rng));
    index.Grow(1);
    index.Set(index.size() - 1, rows.back());
  }
  // One batch of 20 queries, over rows in another order than the index's
  // and more of them than the kernels take at a time.
  std::vector<std::vector<float>> queries;
  std::vector<QuantizedL1Index::Query> codes;
  for (int q = 0; q < 20; ++q) {
    queries.push_back(GoodLikeHistogram(rng));
    codes.push_back(index.Quantize(queries.back()));
  }
  std::vector<const QuantizedL1Index::Query*> batch;
  for (const auto& c : codes) batch.push_back(&c);
  std::vector<uint32_t> order;
  for (uint32_t r = 199; r >= 13; --r) order.push_back(r);
  const size_t n = order.size();
  std::vector<uint32_t> sad(batch.size() * n);
  index.SumsOfAbsoluteDifferences(batch, order, sad.data());
  for (size_t q = 0; q < queries.size(); ++q) {
    for (size_t i = 0; i < n; ++i) {
      const uint32_t r = order[i];
      const float exact =
          Distance(DistanceFunction::kManhattan, queries[q], rows[r]);
      const float approximate =
          QuantizedL1Index::kGoodStep * static_cast<float>(sad[q * n + i]);
      EXPECT_LE(std::fabs(exact - approximate),
                (codes[q].error + index.error(r)) * 1.001f + 1e-5f)
          << "query " << q << " row " << r;
    }
  }
  // Removal keeps the rows aligned with the memory's swap-with-last.
  index.RemoveRow(0);
  const QuantizedL1Index::Query last = index.Quantize(rows.back());
  const QuantizedL1Index::Query* one[] = {&last};
  const uint32_t first[] = {0};
  index.SumsOfAbsoluteDifferences(one, first, sad.data());
  EXPECT_EQ(sad[0], 0u);
}

// Every dimension (padding to 32 bytes, odd numbers of 32-byte blocks) and
// every batch size (the kernels take queries four at a time) sums exactly.
TEST(QuantizedL1IndexTest, SumsAreExactForEveryShape) {
  std::mt19937 rng(9);
  std::uniform_real_distribution<float> value(0.0f, 0.3f);
  for (size_t dimension : {1, 31, 75, 675, 3000}) {
    QuantizedL1Index index(dimension, QuantizedL1Index::kGoodStep);
    const auto random_values = [&] {
      std::vector<float> v(dimension);
      for (float& x : v) x = value(rng);
      return v;
    };
    // Set and Quantize encode alike, so a row's codes are its
    // quantized values.
    std::vector<QuantizedL1Index::Query> rows;
    for (int r = 0; r < 9; ++r) {
      const std::vector<float> values = random_values();
      index.Grow(1);
      index.Set(index.size() - 1, values);
      rows.push_back(index.Quantize(values));
    }
    for (size_t batch : {1, 3, 4, 6, 70}) {
      std::vector<QuantizedL1Index::Query> queries;
      std::vector<const QuantizedL1Index::Query*> pointers;
      for (size_t q = 0; q < batch; ++q) {
        queries.push_back(index.Quantize(random_values()));
      }
      for (const auto& q : queries) pointers.push_back(&q);
      std::vector<uint32_t> sad(batch * index.size());
      std::vector<uint32_t> all(index.size());
      std::iota(all.begin(), all.end(), 0u);
      index.SumsOfAbsoluteDifferences(pointers, all, sad.data());
      for (size_t r = 0; r < index.size(); ++r) {
        for (size_t q = 0; q < batch; ++q) {
          uint32_t expected = 0;
          for (size_t i = 0; i < dimension; ++i) {
            expected += static_cast<uint32_t>(
                std::abs(int{queries[q].codes[i]} - int{rows[r].codes[i]}));
          }
          ASSERT_EQ(sad[q * index.size() + r], expected)
              << "dimension " << dimension << " batch " << batch << " row " << r
              << " query " << q;
        }
      }
    }
  }
}

// A sparse colour histogram of 128 cells with one dominant cell (the dark
// points of most views), summing to 1.
std::vector<float> ColorHistogramLike(std::mt19937& rng) {
  std::uniform_real_distribution<float> value(0.0f, 1.0f);
  std::vector<float> h(128, 0.0f);
  float sum = 0;
  for (int i = 0; i < 128; ++i) {
    if (value(rng) < 0.15f) h[i] = value(rng);
    sum += h[i];
  }
  h[rng() % 4] += 4 * sum + 0.1f;
  sum = 0;
  for (float v : h) sum += v;
  for (float& v : h) v /= sum;
  return h;
}

// The index must change nothing: the same neighbours and distances as a
// brute-force scan with the plain distance, for Manhattan and Gower, with and
// without colour (the paper's HSV equation, and a histogram bounded by its
// own index), after deletions too.
TEST(QuantizedL1IndexTest, RecognitionStaysExact) {
  for (DistanceFunction distance :
       {DistanceFunction::kManhattan, DistanceFunction::kGower}) {
    for (ColorModel model : {ColorModel::kPerPoint, ColorModel::kHistogram}) {
      for (float w : {0.0f, 0.4f, 0.9f, 1.0f}) {
        if (w == 0 && model == ColorModel::kHistogram) continue;
        RecognitionOptions options;
        options.distance = distance;
        options.color.space = w > 0 ? ColorSpace::kHsv : ColorSpace::kNone;
        options.color.model = model;
        options.color.bins = {8, 4, 4};
        options.color_weight = w;
        std::unique_ptr<PerceptualMemory> memory =
            *PerceptualMemory::Create(options);
        std::mt19937 rng(11);
        std::uniform_real_distribution<float> unit(0.0f, 1.0f);
        const auto view = [&] {
          ObjectView v{GoodLikeHistogram(rng), {}};
          if (model == ColorModel::kHistogram) {
            v.color = ColorHistogramLike(rng);
          } else if (w > 0) {
            v.color = {360 * unit(rng), unit(rng), 255 * unit(rng)};
          }
          return v;
        };
        std::vector<Instance> stored;
        for (int i = 0; i < 600; ++i) {
          const ObjectView v = view();
          const InstanceId id = *memory->Teach(absl::StrCat("c", i % 7), v, {});
          stored.push_back({id, "", v, {}});
        }
        for (int i = 0; i < 600; i += 5) {
          ASSERT_TRUE(memory->DeleteInstance(stored[i].id).ok());
        }
        const std::string name =
            absl::StrCat(std::string(DistanceFunctionName(distance)), " ",
                         std::string(ColorModelName(model)), " w=", w);
        for (int q = 0; q < 25; ++q) {
          // Some queries are stored views (distance 0), most are new.
          const ObjectView query = q % 5 == 0 ? stored[q * 7 + 1].view : view();
          std::vector<std::pair<float, InstanceId>> expected;
          for (int i = 0; i < 600; ++i) {
            if (i % 5 == 0) continue;
            expected.emplace_back(
                WeightedDistance(query.shape, query.color, stored[i].view.shape,
                                 stored[i].view.color, options),
                stored[i].id);
          }
          std::sort(expected.begin(), expected.end());
          absl::StatusOr<RecognitionResult> result =
              memory->Recognize(query, 10);
          ASSERT_TRUE(result.ok());
          ASSERT_EQ(result->neighbours.size(), 10u);
          for (size_t k = 0; k < 10; ++k) {
            EXPECT_EQ(result->neighbours[k].distance, expected[k].first)
                << name << " k=" << k;
            if (w < 1) {  // with w = 1 random colours may tie
              EXPECT_EQ(result->neighbours[k].id, expected[k].second)
                  << name << " k=" << k;
            }
          }
        }
      }
    }
  }
}

// Colour histograms reach 1, so their index has a coarser step; its bounds
// hold as the shape's do.
TEST(QuantizedL1IndexTest, ColorHistogramBoundsHold) {
  std::mt19937 rng(5);
  QuantizedL1Index index(128, QuantizedL1Index::kColorHistogramStep);
  std::vector<std::vector<float>> rows;
  for (int i = 0; i < 100; ++i) {
    rows.push_back(ColorHistogramLike(rng));
    index.Grow(1);
    index.Set(index.size() - 1, rows.back());
  }
  std::vector<float> query = ColorHistogramLike(rng);
  const QuantizedL1Index::Query codes = index.Quantize(query);
  std::vector<uint32_t> sad(100);
  const QuantizedL1Index::Query* queries[] = {&codes};
  std::vector<uint32_t> all(100);
  std::iota(all.begin(), all.end(), 0u);
  index.SumsOfAbsoluteDifferences(queries, all, sad.data());
  for (int r = 0; r < 100; ++r) {
    float l1 = 0;
    for (int i = 0; i < 128; ++i) l1 += std::fabs(query[i] - rows[r][i]);
    const float approximate = index.step() * static_cast<float>(sad[r]);
    EXPECT_LE(std::fabs(l1 - approximate),
              (codes.error + index.error(r)) * 1.0001f + 1e-6f);
    EXPECT_LT(index.error(r), 0.1f);  // the dominant cell does not clamp
  }
}

}  // namespace
}  // namespace objmem
