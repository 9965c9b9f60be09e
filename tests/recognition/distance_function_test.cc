#include "recognition/distance_function.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

namespace objmem {
namespace {

// P = (0.5, 0.5, 0), Q = (0.25, 0.25, 0.5); every expected value is worked
// out by hand in the comment beside it.
const std::vector<float> kP = {0.5f, 0.5f, 0.0f};
const std::vector<float> kQ = {0.25f, 0.25f, 0.5f};

float D(DistanceFunction f) { return Distance(f, kP, kQ); }

TEST(DistanceFunctionTest, HandComputedValues) {
  // sqrt(0.25² + 0.25² + 0.5²) = sqrt(0.375)
  EXPECT_NEAR(D(DistanceFunction::kEuclidean), 0.6123724, 1e-6);
  // 0.25 + 0.25 + 0.5
  EXPECT_NEAR(D(DistanceFunction::kManhattan), 1.0, 1e-6);
  // 2 · 0.0625 / 0.75 + 0.25 / 0.5
  EXPECT_NEAR(D(DistanceFunction::kChiSquared), 2.0 / 3.0, 1e-6);
  // 2 · 0.0625 / 0.25 + 0.25 / 0.5
  EXPECT_NEAR(D(DistanceFunction::kPearson), 1.0, 1e-6);
  // 2 · 0.0625 / 0.5; the bin with P = 0 contributes 0
  EXPECT_NEAR(D(DistanceFunction::kNeyman), 0.25, 1e-6);
  // 2 · 0.25 / 0.75 + 0.5 / 0.5
  EXPECT_NEAR(D(DistanceFunction::kCanberra), 5.0 / 3.0, 1e-6);
  // 2 · 0.5 ln 2; the bin with P = 0 contributes 0
  EXPECT_NEAR(D(DistanceFunction::kKullbackLeibler), std::log(2.0), 1e-6);
  // 2 · 0.25 ln 2; the bin with P = 0 contributes 0
  EXPECT_NEAR(D(DistanceFunction::kJeffreys), 0.5 * std::log(2.0), 1e-6);
  // (0.5 + 0.5 + 0.5) / 2
  EXPECT_NEAR(D(DistanceFunction::kMotyka), 0.75, 1e-6);
  // 1 − 0.25 / (sqrt(0.5) · sqrt(0.375))
  EXPECT_NEAR(D(DistanceFunction::kCosine), 1.0 - 0.25 / std::sqrt(0.1875),
              1e-6);
  // 0.375 / (0.5 + 0.375)
  EXPECT_NEAR(D(DistanceFunction::kDice), 0.375 / 0.875, 1e-6);
  // −ln(2 · sqrt(0.125))
  EXPECT_NEAR(D(DistanceFunction::kBhattacharyya),
              -std::log(2 * std::sqrt(0.125)), 1e-6);
  // 1.0 / 3 bins
  EXPECT_NEAR(D(DistanceFunction::kGower), 1.0 / 3.0, 1e-6);
  // 1.0 / 2.0
  EXPECT_NEAR(D(DistanceFunction::kSorensen), 0.5, 1e-6);
}

TEST(DistanceFunctionTest, ZeroBinsContributeNothing) {
  const std::vector<float> p = {1.0f, 0.0f};
  const std::vector<float> q = {0.0f, 1.0f};
  // Pearson divides by Q: only the second bin counts, (0 − 1)² / 1.
  EXPECT_FLOAT_EQ(Distance(DistanceFunction::kPearson, p, q), 1.0f);
  EXPECT_FLOAT_EQ(Distance(DistanceFunction::kNeyman, p, q), 1.0f);
  // Logarithms with a zero on either side are skipped.
  EXPECT_FLOAT_EQ(Distance(DistanceFunction::kKullbackLeibler, p, q), 0.0f);
  EXPECT_FLOAT_EQ(Distance(DistanceFunction::kJeffreys, p, q), 0.0f);
  // Disjoint supports: nothing is farther.
  EXPECT_TRUE(std::isinf(Distance(DistanceFunction::kBhattacharyya, p, q)));
  // 0/0 bins in χ² and Canberra.
  const std::vector<float> a = {0.5f, 0.5f, 0.0f};
  EXPECT_FLOAT_EQ(Distance(DistanceFunction::kChiSquared, a, a), 0.0f);
  EXPECT_FLOAT_EQ(Distance(DistanceFunction::kCanberra, a, a), 0.0f);
  // All-zero histograms.
  const std::vector<float> zero = {0.0f, 0.0f, 0.0f};
  for (DistanceFunction f : kAllDistanceFunctions) {
    if (f == DistanceFunction::kBhattacharyya) continue;
    EXPECT_TRUE(std::isfinite(Distance(f, zero, zero)))
        << DistanceFunctionName(f);
  }
  EXPECT_FLOAT_EQ(Distance(DistanceFunction::kCosine, zero, a), 1.0f);
}

std::vector<float> RandomHistogram(std::mt19937& rng, size_t n) {
  std::uniform_real_distribution<float> value(0.0f, 1.0f);
  std::bernoulli_distribution empty(0.4);  // GOOD histograms are sparse
  std::vector<float> h(n);
  float sum = 0;
  for (float& v : h) {
    v = empty(rng) ? 0.0f : value(rng);
    sum += v;
  }
  for (float& v : h) v /= sum;
  return h;
}

TEST(DistanceFunctionTest, PropertiesOnRandomHistograms) {
  std::mt19937 rng(42);
  for (int trial = 0; trial < 50; ++trial) {
    const std::vector<float> p = RandomHistogram(rng, 675);
    const std::vector<float> q = RandomHistogram(rng, 675);
    for (DistanceFunction f : kAllDistanceFunctions) {
      const std::string name(DistanceFunctionName(f));
      const float pq = Distance(f, p, q);
      EXPECT_GE(pq, 0.0f) << name;
      EXPECT_FALSE(std::isnan(pq)) << name;
      if (HasIdentity(f)) {
        EXPECT_NEAR(Distance(f, p, p), 0.0f, 1e-5) << name;
      } else {
        EXPECT_NEAR(Distance(f, p, p), 0.5f, 1e-5) << name;  // Motyka
      }
      if (IsSymmetric(f)) {
        EXPECT_NEAR(pq, Distance(f, q, p), 1e-5 * std::max(1.0f, pq)) << name;
      }
    }
  }
  // KL, Pearson and Neyman really are asymmetric.
  const std::vector<float> p = RandomHistogram(rng, 675);
  const std::vector<float> q = RandomHistogram(rng, 675);
  EXPECT_NE(Distance(DistanceFunction::kPearson, p, q),
            Distance(DistanceFunction::kPearson, q, p));
}

TEST(DistanceFunctionTest, NamesRoundTrip) {
  for (DistanceFunction f : kAllDistanceFunctions) {
    absl::StatusOr<DistanceFunction> parsed =
        ParseDistanceFunction(DistanceFunctionName(f));
    ASSERT_TRUE(parsed.ok());
    EXPECT_EQ(*parsed, f);
  }
  absl::StatusOr<DistanceFunction> bad = ParseDistanceFunction("hamming");
  EXPECT_EQ(bad.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(bad.status().message().find("manhattan"), std::string::npos);
}

}  // namespace
}  // namespace objmem
