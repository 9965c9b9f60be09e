#include "memory/quantized_l1_index.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <numeric>
#include <random>
#include <thread>

#include "absl/strings/str_cat.h"
#include "memory/perceptual_memory.h"
#include "recognition/distance_function.h"
#include "recognition/weighted_distance.h"
#include "tests/test_data.h"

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

// The reruns under OBJMEM_SIMD=sse2 and =portable (tests/memory/
// CMakeLists.txt) scan with the kernel they pin; unset, with the best the
// CPU has.
TEST(QuantizedL1IndexTest, ScansWithThePinnedKernel) {
  EXPECT_EQ(QuantizedL1Index::KernelName(), testing::ExpectedSimdKernel());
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

// The coarse codes' sums bound the exact L1 from below for every pair: GOOD
// (85 sums of 8, the last of 3 values) with dominant bins whose sums clamp at
// 255 codes, and colour histograms (64 sums); rows keep their coarse codes
// as others are removed. Without pooling, a query has no coarse codes.
TEST(QuantizedL1IndexTest, CoarseSumsBoundTheL1FromBelow) {
  std::mt19937 rng(11);
  for (const bool good : {true, false}) {
    const size_t dimension = good ? 675 : 512;
    QuantizedL1Index index(dimension,
                           good ? QuantizedL1Index::kGoodStep
                                : QuantizedL1Index::kColorHistogramStep,
                           good ? 3 : 1, 8);
    ASSERT_TRUE(index.pooled());
    const auto random_row = [&] {
      if (good) return GoodLikeHistogram(rng);
      std::vector<float> h(dimension);
      std::exponential_distribution<float> mass(1.0f);
      float sum = 0;
      for (size_t i = 0; i < dimension; i += 3) sum += h[i] = mass(rng);
      for (float& v : h) v /= sum;
      return h;
    };
    std::vector<std::vector<float>> rows;
    for (int i = 0; i < 300; ++i) {
      rows.push_back(random_row());
      index.Grow(1);
      index.Set(index.size() - 1, rows.back());
    }
    // Removals move the last row into the hole, with its coarse codes.
    for (int i = 0; i < 40; ++i) {
      const size_t row = rng() % rows.size();
      index.RemoveRow(row);
      rows[row] = rows.back();
      rows.pop_back();
    }
    std::vector<uint32_t> all(rows.size());
    std::iota(all.begin(), all.end(), 0u);
    std::vector<uint32_t> sad(rows.size());
    size_t pruning = 0;
    for (int q = 0; q < 20; ++q) {
      // Fresh queries, and stored rows (whose coarse sum to themselves is 0).
      const std::vector<float> query =
          q < 15 ? random_row() : rows[q * 17 % rows.size()];
      const QuantizedL1Index::Query codes = index.Quantize(query);
      ASSERT_EQ(codes.coarse_codes.size() % 32, 0u);
      index.CoarseSumsOfAbsoluteDifferences(codes, all, sad.data());
      for (size_t r = 0; r < rows.size(); ++r) {
        double l1 = 0;
        for (size_t i = 0; i < dimension; ++i) {
          l1 += std::fabs(static_cast<double>(query[i]) - rows[r][i]);
        }
        const double lower =
            static_cast<double>(index.step()) * sad[r] -
            (static_cast<double>(codes.coarse_error) + index.coarse_error(r));
        EXPECT_LE(lower, l1)
            << "good " << good << " query " << q << " row " << r;
        // Not vacuous: the bound is positive for most pairs.
        pruning += lower > 0;
        if (q >= 15 && std::memcmp(rows[r].data(), query.data(),
                                   dimension * sizeof(float)) == 0) {
          EXPECT_EQ(sad[r], 0u);
        }
      }
    }
    EXPECT_GT(pruning, rows.size() * 20 / 2) << "good " << good;
    // Where every difference in a group has one sign, the sums' L1 is the
    // L1 itself: only the errors keep the bound below it, so they must be
    // whole. A row against itself scaled up a little is such a pair.
    for (size_t r = 0; r < rows.size(); ++r) {
      std::vector<float> query = rows[r];
      for (float& v : query) v *= 1.0f + 0.01f * static_cast<float>(r % 7);
      const QuantizedL1Index::Query codes = index.Quantize(query);
      const uint32_t row[] = {static_cast<uint32_t>(r)};
      index.CoarseSumsOfAbsoluteDifferences(codes, row, sad.data());
      double l1 = 0;
      for (size_t i = 0; i < dimension; ++i) {
        l1 += std::fabs(static_cast<double>(query[i]) - rows[r][i]);
      }
      EXPECT_LE(
          static_cast<double>(index.step()) * sad[0] -
              (static_cast<double>(codes.coarse_error) + index.coarse_error(r)),
          l1)
          << "good " << good << " scaled row " << r;
    }
  }
  // The tightest case: each sum just below a code's midpoint in the row and
  // just above it in the query, so the codes differ by one where the sums
  // differ by 0.02 steps. The bound then equals the L1 but for the errors'
  // rounding up: any error left out would break it.
  QuantizedL1Index tight(64, QuantizedL1Index::kColorHistogramStep, 1, 8);
  std::vector<float> row(64, 0.0f), query(64, 0.0f);
  for (size_t g = 0; g < 8; ++g) {
    row[g * 8] = 10.49f * tight.step();
    query[g * 8] = 10.51f * tight.step();
  }
  tight.Grow(1);
  tight.Set(0, row);
  const QuantizedL1Index::Query codes = tight.Quantize(query);
  const uint32_t only[] = {0};
  uint32_t sad = 0;
  tight.CoarseSumsOfAbsoluteDifferences(codes, only, &sad);
  EXPECT_EQ(sad, 8u);
  double l1 = 0;
  for (size_t i = 0; i < 64; ++i) {
    l1 += std::fabs(static_cast<double>(query[i]) - row[i]);
  }
  const double lower =
      static_cast<double>(tight.step()) * sad -
      (static_cast<double>(codes.coarse_error) + tight.coarse_error(0));
  EXPECT_LE(lower, l1);
  EXPECT_GT(lower, 0.9 * l1);

  QuantizedL1Index plain(675, QuantizedL1Index::kGoodStep);
  EXPECT_FALSE(plain.pooled());
  std::mt19937 other(1);
  EXPECT_TRUE(plain.Quantize(GoodLikeHistogram(other)).coarse_codes.empty());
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

// A histogram of `points` points over `cells` cells (each of three parts
// for GOOD), as GOOD and the colour histogram divide it: (float)k /
// (float)T for each part's counts k and total T.
std::vector<float> CountHistogram(std::mt19937& rng, size_t cells, size_t parts,
                                  int points) {
  std::vector<float> h(cells * parts);
  std::uniform_int_distribution<size_t> cell(0, cells / 3);  // a third used
  for (size_t part = 0; part < parts; ++part) {
    std::vector<int> k(cells);
    for (int p = 0; p < points; ++p) ++k[cell(rng) * 3 % cells];
    for (size_t i = 0; i < cells; ++i) {
      h[part * cells + i] =
          static_cast<float>(k[i]) / static_cast<float>(points);
    }
  }
  return h;
}

void ExpectBitForBit(const QuantizedL1Index& index, size_t row,
                     const std::vector<float>& values,
                     const std::string& where) {
  std::vector<float> got(index.dimension(), 1.0f);
  index.Values(row, got.data());
  EXPECT_EQ(std::memcmp(got.data(), values.data(), values.size() * 4), 0)
      << where;
}

// Set keeps each row in the smallest form that rebuilds it bit for bit:
// counts of a few thousand points in 4 bits, of tens of thousands with
// outliers beside them, and in floats what are not counts (arbitrary
// floats, -0, a value no total gives, a part whose smallest count is too
// large to find its total: millions of points). Rows
// move with deletions in every form, and Set runs on several threads.
TEST(QuantizedL1IndexTest, ValuesAreRebuiltBitForBitInEachForm) {
  using Form = QuantizedL1Index::Form;
  std::mt19937 rng(12);
  QuantizedL1Index index(675, QuantizedL1Index::kGoodStep, 3);
  struct Case {
    std::string name;
    std::vector<float> values;
    Form form;
  };
  std::vector<Case> cases;
  for (int points : {10, 172, 1455, 5837, 10000}) {
    cases.push_back({absl::StrCat(points, " points"),
                     CountHistogram(rng, 225, 3, points), Form::kNibbles});
  }
  for (int points : {20000, 60000}) {
    cases.push_back({absl::StrCat(points, " points"),
                     CountHistogram(rng, 225, 3, points), Form::kPatched});
  }
  cases.push_back({"5,000,000 points", CountHistogram(rng, 225, 3, 5000000),
                   Form::kFloats});
  std::vector<float> empty_part = CountHistogram(rng, 225, 3, 900);
  std::fill_n(empty_part.begin() + 225, 225, 0.0f);
  cases.push_back({"an empty projection", empty_part, Form::kNibbles});
  std::vector<float> different = CountHistogram(rng, 225, 3, 700);
  const std::vector<float> other = CountHistogram(rng, 225, 3, 3001);
  std::copy_n(other.begin() + 450, 225, different.begin() + 450);
  cases.push_back({"a total per projection", different, Form::kNibbles});
  cases.push_back({"floats", GoodLikeHistogram(rng), Form::kFloats});
  std::vector<float> negative_zero = CountHistogram(rng, 225, 3, 900);
  negative_zero[5] = -0.0f;
  cases.push_back({"-0", negative_zero, Form::kFloats});
  std::vector<float> off = CountHistogram(rng, 225, 3, 900);
  off[300] = std::nextafter(off[300], 1.0f);
  cases.push_back({"a value no total gives", off, Form::kFloats});
  // 10^12 is 10^12 · T over the total T the small values give: no count.
  std::vector<float> huge = CountHistogram(rng, 225, 3, 900);
  huge[100] = 1e12f;
  cases.push_back({"a value far above 1", huge, Form::kFloats});

  // Set on two threads at once, each half of the rows.
  index.Grow(cases.size());
  std::thread other_half([&] {
    for (size_t r = 1; r < cases.size(); r += 2) index.Set(r, cases[r].values);
  });
  for (size_t r = 0; r < cases.size(); r += 2) index.Set(r, cases[r].values);
  other_half.join();
  for (size_t r = 0; r < cases.size(); ++r) {
    EXPECT_EQ(index.form(r), cases[r].form) << cases[r].name;
    ExpectBitForBit(index, r, cases[r].values, cases[r].name);
  }
  // Deletions move the last row into the hole, whatever the two forms.
  std::vector<size_t> order(cases.size());
  std::iota(order.begin(), order.end(), 0);
  while (!order.empty()) {
    const size_t row = rng() % order.size();
    index.RemoveRow(row);
    order[row] = order.back();
    order.pop_back();
    ASSERT_EQ(index.size(), order.size());
    for (size_t r = 0; r < order.size(); ++r) {
      EXPECT_EQ(index.form(r), cases[order[r]].form) << cases[order[r]].name;
      ExpectBitForBit(index, r, cases[order[r]].values,
                      cases[order[r]].name + " moved");
    }
  }

  // A colour histogram (one part, step 1/255): 4 bits to about 3,000
  // points, outliers beyond.
  QuantizedL1Index color(512, QuantizedL1Index::kColorHistogramStep);
  const std::vector<float> few = CountHistogram(rng, 512, 1, 1500);
  const std::vector<float> many = CountHistogram(rng, 512, 1, 20000);
  color.Grow(2);
  color.Set(0, few);
  color.Set(1, many);
  EXPECT_EQ(color.form(0), Form::kNibbles);
  EXPECT_EQ(color.form(1), Form::kPatched);
  ExpectBitForBit(color, 0, few, "colour, 1,500 points");
  ExpectBitForBit(color, 1, many, "colour, 20,000 points");
}

}  // namespace
}  // namespace objmem
